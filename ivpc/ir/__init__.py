"""The typed intermediate representation: one model of a mission, every node with a Span."""
