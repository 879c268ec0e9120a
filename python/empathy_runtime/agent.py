"""One slot of a world served over zenoh, played from Python.

The join, the env-server's proof, the signed actions and notices, the
reconnects and the exits are the Rust agent's own; this class drives them.
Two styles::

    agent = Agent(["--world", "demo", "--slot", "helper"])
    obs, info = agent.reset()
    while True:
        obs, reward, terminated, truncated, info = agent.step(action)
        if terminated:
            obs, info = agent.reset()      # SessionOver once the session completed

    Agent([...]).run(policy)               # policy(obs, info) -> action

In ``run`` the Rust agent calls the policy on its own thread (under the
GIL), so a tick costs no thread hop; ``reset``/``step`` hand each view
across a channel. How a run ends is named as the exit-code table names it:
a completed session ends ``run`` (``exit()[0] == "Done"``) and raises
``SessionOver`` from ``reset``; ServerLost, Refused, Replaced, Interrupted
and Failure are raised.
"""

from __future__ import annotations

from . import _native
from .spaces import action_space, check_action, observation_space, to_obs


class SessionOver(_native.EmpathyError):
    """The session completed: nothing more to play (exit code 0)."""


class Agent:
    def __init__(self, args, timeout=None, masked="raise"):
        """`args`: the `agent` command's flags (--world, --slot, --id,
        --connect, --mode, --replace, --world-key, --wait, ...), checked
        now (Usage); the agent joins at the first reset(), step() or run().
        `timeout`: seconds to wait for any one event in reset/step (None:
        the agent's own --wait governs how long it looks for an env-server).
        """
        if masked not in ("raise", "world"):
            raise _native.Usage(f"masked={masked!r}: 'raise' or 'world'")
        self._args = [str(a) for a in args]
        _native.check_agent_args(self._args)
        self._check_mask = masked == "raise"
        self._timeout = timeout
        self._link = None
        self._map_len = None
        self.info: dict = {}
        self.action_space = None
        self.observation_space = None

    # ---- the blocking style -------------------------------------------

    def _linked(self):
        if self._link is None:
            self._link = _native.AgentLink(self._args)
        return self._link

    def _recv(self):
        while True:
            ev = self._linked().recv(self._timeout)
            if ev[0] != "joined":
                return ev
            self.info = ev[1]
            self.action_space = action_space(len(self.info["acts"]))

    def _obs(self, raw, info):
        # The map's size is the first task view's (a self-experience room
        # has none); fixed from then on.
        if self.observation_space is None and info.get("phase") == "task":
            self._map_len = self._link.map_len()
            self.observation_space = observation_space(self._map_len, len(self.info["acts"]))
        return to_obs(raw, self._map_len)

    def reset(self):
        """Waits for the first view of the next episode: (obs, info)."""
        while True:
            ev = self._recv()
            if ev[0] == "obs":
                return self._obs(ev[2], ev[3]), ev[3]
            if ev[0] == "over":
                raise SessionOver("the session is over")

    def step(self, action):
        """Sends `action` (act*3+shown) and waits for what it led to."""
        if self.action_space is None:
            raise _native.Usage("no view to answer yet: call reset() first")
        act, shown = check_action(self.action_space, action)
        self._link.act(act, shown, self._check_mask)
        ev = self._recv()
        if ev[0] == "obs":
            return self._obs(ev[2], ev[3]), float(ev[1]), False, False, ev[3]
        if ev[0] == "done":
            return self._obs(ev[2], ev[3]), float(ev[1]), True, False, ev[3]
        # The session ended between two views.
        return None, 0.0, False, True, {}

    # ---- the callback style -------------------------------------------

    def run(self, policy):
        """Plays `policy(obs, info) -> action` until the session ends;
        returns the number of actions sent. The policy also sees each
        episode's terminal view (``info["done"]``, its return ignored), so
        it can learn from the last reward (``info["reward"]``): exactly as
        :func:`empathy_runtime.play` calls it in process. What the policy
        raises ends the run (the agent leaves) and is raised here."""
        if self._link is not None:
            raise _native.Usage("run() plays a fresh agent: this one already joined through reset()/step()")
        sent = 0
        spaces = {}
        check_mask = self._check_mask

        def call(raw, info, n_acts, map_len):
            nonlocal sent
            space = spaces.get("a")
            if space is None:
                space = spaces["a"] = action_space(n_acts)
            obs = to_obs(raw, map_len)
            a = policy(obs, info)
            if info["done"]:
                return None
            act, shown = check_action(space, a)
            sent += 1
            return act, shown

        self._link = _native.AgentLink(self._args, call, check_mask)
        while True:
            ev = self._link.recv(None)
            if ev[0] == "joined":
                self.info = ev[1]
            elif ev[0] == "over":
                return sent

    def exit(self):
        """How the run ended: (name in the exit-code table, detail), or None."""
        return None if self._link is None else self._link.exit()

    def close(self):
        """Leaves the world (a signed Leave)."""
        if self._link is not None:
            self._link.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
