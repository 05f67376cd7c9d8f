"""Try the browser path by hand: ``python -m study_app.serving.demo [--port 8080] [--realtime]``.

Serves gridnav episodes (turn-based, W/A/S/D) through `BrowserParticipant` and the one step
loop, with instructions, a task question, a Likert questionnaire and a closing page; with
``--realtime`` the synthetic held-key domain at 20 steps/s instead. Not the study: no
protocol, no store, no counterbalancing (that is ``sessions``); progress lives in memory,
and a participant who comes back with the same id continues at the next episode (within
30 s, the very step that was waiting).
"""

from __future__ import annotations

import argparse
import threading
import time

from assistant.base import Unassisted
from assistant.loop import RealTimeClock, run_episode
from study_app.participation.participant import BrowserParticipant, ParticipantDisconnected
from study_app.serving.server import StudyServer

INSTRUCTIONS = {
    "gridnav": (
        "You will find your way to a goal in a 5x5 grid. The goal pose is the green triangle.\n\n"
        "You never see where you are: each step you are told one object in front of you, and the "
        "orange circles show where your map puts it.\n\n"
        "Keys: W moves forward, A and D turn, S stays and looks again. Each press is one step."
    ),
    "dot": (
        "Hold the arrow keys (or A and D) to move the blue dot. It moves while a key is held and "
        "stops when you let go.\n\nThe episode starts with your first key press."
    ),
}
ITEMS = ["The task was easy.", "I felt in control of what happened.", "The screen was easy to read."]


def _episode_setup(p: BrowserParticipant, realtime: bool, index: int, total: int):
    if realtime:
        from study_app.serving import synthetic

        env = synthetic.DotEnv(max_steps=200)
        p.configure(
            controls=synthetic.controls(20.0),
            screen=synthetic.make_screen(max_steps=200),
            max_steps=200,
            label=f"Episode {index + 1} of {total}",
        )
        return env, RealTimeClock(20.0)
    from domains.registry import get_plugin

    plugin = get_plugin("gridnav")
    options = plugin.options()
    env = plugin.make_env(options)
    screen = plugin.make_screen(options, practice=False)

    def screen_for_task(goal):
        screen.reset(goal)
        return screen.frame

    p.configure(controls=plugin.controls, max_steps=env.max_steps, label=f"Episode {index + 1} of {total}", screen_for_task=screen_for_task)
    return env, None


class Demo:
    def __init__(self, server: StudyServer, episodes: int, realtime: bool):
        self.server, self.episodes, self.realtime = server, episodes, realtime
        self.done: dict[str, int] = {}  # pid -> episodes finished
        self.running: set[str] = set()
        self.lock = threading.Lock()

    def on_participant(self, p: BrowserParticipant, resumed: bool) -> None:
        with self.lock:
            if p.pid in self.running:
                return  # the session thread is still waiting in a call; it continues on this tab
            self.running.add(p.pid)
        threading.Thread(target=self.session, args=(p,), name=f"demo-{p.pid}", daemon=True).start()

    def session(self, p: BrowserParticipant) -> None:
        reg = self.server.registry
        total = self.episodes
        try:
            start = self.done.get(p.pid, 0)
            if start == 0:
                p.show_progress(0, total + 1, "Instructions")
                p.show_instructions(INSTRUCTIONS["dot" if self.realtime else "gridnav"])
            for i in range(start, total):
                p.show_progress(i, total + 1, f"Episode {i + 1} of {total}")
                reg.update(p.pid, block="demo", condition="unassisted", episode=f"{i + 1}/{total}")
                env, clock = _episode_setup(p, self.realtime, i, total)
                ep = run_episode(env, Unassisted(), p, seed=1000 + i, clock=clock, measure=p.timing_measure)
                p.answer_task(
                    {"prompt": "Did you reach the goal?" if not self.realtime else "How did it go?", "options": ["Yes", "No", "Not sure"]}
                )
                self.done[p.pid] = i + 1
                lags = [s.measures["browser_lag_steps"] for s in ep.steps if s.measures["browser_lag_steps"] is not None]
                print(
                    f"[demo] {p.pid}: episode {i + 1} done, {len(ep.steps)} steps, "
                    f"median lag {sorted(lags)[len(lags) // 2] if lags else '-'} steps",
                    flush=True,
                )
            p.show_progress(total, total + 1, "Questionnaire")
            answers = p.answer_questionnaire("A few questions", ITEMS)
            print(f"[demo] {p.pid}: questionnaire {answers}", flush=True)
            p.show_progress(total + 1, total + 1, "Done")
            p.show_closing("That was all. Thank you for trying the demo!")
        except ParticipantDisconnected as exc:
            print(f"[demo] {exc}; they continue at episode {self.done.get(p.pid, 0) + 1} when back", flush=True)
        finally:
            with self.lock:
                self.running.discard(p.pid)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m study_app.serving.demo", description=__doc__.split("\n\n")[0])
    ap.add_argument("--host", default="127.0.0.1", help="interface to listen on (0.0.0.0: every interface)")
    ap.add_argument("--port", type=int, default=8080, help="port (0: any free port)")
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--realtime", action="store_true", help="the synthetic held-key domain at 20 steps/s")
    args = ap.parse_args(argv)
    server = StudyServer(args.host, args.port, title="ASE study (demo)", participant_options={"reconnect_grace_s": 30.0})
    demo = Demo(server, args.episodes, args.realtime)
    server.on_participant(demo.on_participant)
    server.print_urls()
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
