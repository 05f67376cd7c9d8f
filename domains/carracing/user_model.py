"""The hypothesis space of the driving study: a singleton (paper appendix, Car Racing).

The participant's belief update b_H is the assistant's own (the world model's RNN fed the
frames shown), except that it ignores the delay flag: every frame is taken as live. There
is nothing to learn, so a "fit" returns the one model; a version names the world model it
stands for (the hash of its weights), and loading it gives that world model.
"""

from __future__ import annotations

from domains.base import ModelVersion
from domains.kinds.latent import SingletonFamily


class CarRacingFamily(SingletonFamily):
    """`domains.kinds.latent.SingletonFamily` of the world model its options load."""

    def params(self, options) -> dict:
        return {"belief": "world-model RNN, delay flag ignored", "world_model": self.model(options).sha256[:16]}

    def model(self, options):
        from domains.carracing.networks import world_model_of

        return world_model_of(options)

    def check(self, version: ModelVersion, model) -> None:
        want = version.params.get("world_model")
        if want is not None and want != model.sha256[:16]:
            raise ValueError(f"the model version stands for world model {want}, but the options load {model.sha256[:16]}")
