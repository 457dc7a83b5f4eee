"""Hypothesis strategies for stride's data types (random small games: :mod:`strategies.games`)."""
