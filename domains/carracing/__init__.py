"""Car Racing with observation delay (paper section 4.1.2 and Q5): a world model trained here."""
