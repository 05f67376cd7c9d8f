"""Indoor navigation on a generated floor plan (paper appendix, Q3); see `domains.indoor.plugin`."""
