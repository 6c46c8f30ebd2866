"""``python -m skillchain`` runs the CLI."""

from skillchain.cli import main

main()
