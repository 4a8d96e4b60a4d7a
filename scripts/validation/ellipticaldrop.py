"""Not implemented yet."""
TITLE = "ellipticaldrop"
IMPLEMENTED = False
