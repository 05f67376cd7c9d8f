"""Study sessions: protocols, schedules, the durable store, the runner, replay and analysis."""
