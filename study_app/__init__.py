"""The browser study app (viser) and the `ase-study` command line."""
