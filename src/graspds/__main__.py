"""``python -m graspds`` runs the command line."""

from .cli import main

main()
