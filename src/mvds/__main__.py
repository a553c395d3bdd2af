"""``python -m mvds``: the command-line interface (same as the ``mvds`` command)."""

from .cli import app

if __name__ == "__main__":
    app()
