"""The ``gr1patch`` command line (click).  Nothing imports this package."""
