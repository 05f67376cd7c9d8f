"""MNIST classification under a bandwidth limit: one row of the digit per step (paper 4.1.1, Q1 and Q4).

See `domains.mnist.plugin` (the domain as the platform sees it); the networks are in
`domains.mnist.networks`, the digits in `domains.mnist.data`.
"""
