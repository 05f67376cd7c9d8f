"""The browser study app (viser) and the `ase-study` command line, in five rooms, each
importing only those listed before it:

- `study_app.web`: the page layer over viser (client, key channel, pages, links);
- `study_app.bot`: a scripted participant over the real websocket (``ase-study bot``);
- `study_app.participation`: one participant in a tab as a loop `Participant`;
- `study_app.serving`: a served study, ``ase-study serve`` (`serving.app.StudyApp`);
- `study_app.cli`: the command line, one module per verb group.

``templates/`` and ``static/`` hold every page's HTML, JS and CSS (package data);
``domain_template/`` is what ``ase-study new-domain`` writes.
"""

from sessions.store.provenance import package_version as _package_version

__version__ = _package_version()
"""From the installed package's metadata: pyproject.toml's version is the one source."""
