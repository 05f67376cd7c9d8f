"""Running participants, real or simulated, through the one step loop.

- `sessions.run.runner`: one participant's schedule, every step safe in the store;
- `sessions.run.retraining`: the user model refit between episodes, off the critical path;
- `sessions.run.simulated`: the protocol's simulated user as a participant;
- `sessions.run.simulate`: dry runs and ``ase-study simulate <domain>``;
- `sessions.run.batch`: simulated participants' episodes stepped together;
- `sessions.run.parallel`: independent tasks in this process or on Ray;
- `sessions.run.replay`: stored episodes re-run from their logged actions;
- `sessions.run.power`: power analysis by simulated studies;
- `sessions.run.sweep`: a domain's simulation over a grid;
- `sessions.run.flags`: command-line flags from typed fields;
- `sessions.run.domain_check`: the contract checker for domain authors.

The top room: may import `sessions.protocol`, `sessions.store` and `sessions.analysis`.
"""
