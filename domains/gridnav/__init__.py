"""2D navigation with an incomplete mental map (paper section 4.2.1); see `domains.gridnav.plugin`."""
