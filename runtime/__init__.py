"""stride.runtime — executes emitted controllers: belief, coordination, locomotion, robots, sim."""
