"""Not implemented yet."""
TITLE = "dambreak2fluid"
IMPLEMENTED = False
