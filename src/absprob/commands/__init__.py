"""Sub-commands of the absprob command line, one module each (found by absprob.cli)."""
