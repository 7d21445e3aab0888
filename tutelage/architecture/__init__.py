"""The loop that wires the layers: clocks, run records and the command line."""
