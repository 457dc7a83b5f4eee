"""SLUGS formats: .structuredslugs and .slugsin importers and exporters."""
