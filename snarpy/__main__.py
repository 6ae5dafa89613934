from snarpy.cli import entry

entry()
