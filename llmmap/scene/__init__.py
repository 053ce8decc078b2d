"""Scene understanding: the table scene and which hand can reach what."""
