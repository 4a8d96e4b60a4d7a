"""Not implemented yet."""
TITLE = "taylorgreen"
IMPLEMENTED = False
