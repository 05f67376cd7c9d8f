"""The shipped protocols (YAML). Installed as the package ``sessions.shipped_protocols``
(pyproject.toml maps this folder there), read with ``importlib.resources``: see
`sessions.protocol.shipped_protocol`. Scripts may keep pointing at ``protocols/*.yaml``."""
