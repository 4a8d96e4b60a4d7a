"""Not implemented yet."""
TITLE = "poiseuille"
IMPLEMENTED = False
