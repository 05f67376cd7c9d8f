"""ASE, assistive state estimation: domain-agnostic belief updates, synthesis, user models and assistants."""

from assistant.base import Assistant, Participant, Unassisted
from assistant.loop import Episode, RealTimeClock, Step, VirtualClock, run_episode

__all__ = ["Assistant", "Participant", "Unassisted", "Episode", "Step", "VirtualClock", "RealTimeClock", "run_episode"]
