"""A scripted participant over the real websocket (``ase-study bot``), like oTree's bots.

The room above `study_app.web` (it reads the pages and speaks the channel that
`study_app.web` defines) and below the command line; the server's rooms know nothing of
it. `study_app.bot.wire`: viser's websocket from the client's side; `study_app.bot.screen`:
our pages read as the browser reads them; `study_app.bot.scripted`: the bot itself and
what it measures. Experimenters use it to load-test a deployment; the tests use it to
play sessions through the real server.
"""

from study_app.bot.scripted import Bot, BotError, arun_bots, run_bots

__all__ = ["Bot", "BotError", "arun_bots", "run_bots"]
