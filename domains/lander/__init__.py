"""Lunar Lander with a tilt indicator (paper section 4.2.2); see `domains.lander.plugin`."""
