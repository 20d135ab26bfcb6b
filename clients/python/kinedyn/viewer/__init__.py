"""`kinedyn view`: the live viewer's relay (relay.py) and its wire format (wire.py)."""
