import os
import sys

sys.path.insert(0, os.path.dirname(__file__))


def pytest_collection_modifyitems(items):
    """Tests marked `longest` go first (stable sort: the rest keep their order). Under
    xdist's worksteal schedule one worker then starts the longest at once while the
    others work through the rest and steal its share."""
    items.sort(key=lambda item: item.get_closest_marker("longest") is None)
