"""The hypothesis space of the driving study: a singleton (paper appendix, Car Racing).

The participant's belief update b_H is the assistant's own (the world model's RNN fed the
frames shown), except that it ignores the delay flag: every frame is taken as live. There
is nothing to learn, so a "fit" returns the one model; a version names the world model it
stands for (the hash of its weights), and loading it gives that world model.
"""

from __future__ import annotations

from domains.base import ModelVersion, UserModelFamily


class CarRacingFamily(UserModelFamily):
    def initial(self, options) -> ModelVersion:
        from domains.carracing.networks import world_model_of

        wm = world_model_of(options)
        return ModelVersion(params={"belief": "world-model RNN, delay flag ignored", "world_model": wm.sha256[:16]})

    def fit(self, demos, options, seed, progress=None) -> ModelVersion:
        if progress:
            progress(1.0, "singleton hypothesis space: nothing to fit")
        return self.initial(options)

    def load(self, version: ModelVersion, options):
        from domains.carracing.networks import world_model_of

        wm = world_model_of(options)
        want = version.params.get("world_model")
        if want is not None and want != wm.sha256[:16]:
            raise ValueError(f"the model version stands for world model {want}, but the options load {wm.sha256[:16]}")
        return wm
