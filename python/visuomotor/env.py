"""``visuomotor/Reach-v0``: one trial of the split-brain loop as a Gymnasium episode, a thin
shell over ``visuomotor.Rig``.

- ``reset``: the arm back to the rest pose along the episode's own moves in reverse, the
  scenario's events in force at this episode (their clock goes on across
  episodes: episode k is trial k with k - 1 steps done, so an elongation at step 3000 happens
  in the 3001st episode), then set-target mode (a target the cameras do not see is drawn
  again). ``reset(seed=...)`` reseeds the targets and the camera noise, not the clock.
- observation ``Box(8,)`` float64: ``u_target`` (4, pixels) and where the lamp is seen now (4,
  pixels; when it is not seen, the last seen position again and ``info["seen"]`` false: never
  NaN). At reset, "now" is the look at the rest pose (or ``u_target`` if not seen there).
- action ``Box(3,)``: the command for joints 1-3. By default (``action="normalized"``) in
  ``[-1, 1]``, mapped linearly onto the joint limits (``-1`` the lower, ``1`` the upper limit;
  Gymnasium's checker asks for a normalised box); ``action="rad"`` takes radians, bounded by
  the joint limits. ``info["theta"]`` is the command in radians either way.
- reward: minus the image-space distance ``|u_target - v|`` (pixels, what a camera-only learner
  can know); ``reward="true_mm"``: minus the simulator's true distance (mm).
- a refused motion (the safety zone, the limits) moves nothing: the observation stays, the
  reward is the reward where the arm is minus ``refused_penalty`` (default 100),
  ``info["refused"]`` holds the reason (else None).
- ``terminated`` once the lamp is seen within ``tolerance_px`` of the target (default 1 px);
  ``truncated`` after ``max_moves`` moves (default: the scenario's fine moves + 1, the coarse
  move and the fine moves of a trial).
- ``render_mode="rgb_array"``: both camera images side by side, (height, w0 + w1, 3) uint8.
- Without ``scenario``, the paper's Fig. 7 scenario (on its rapier rig); ``scenario`` is a
  path or a ``visuomotor.Scenario``; ``rig="kinematic"`` etc. overrides its rig.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from . import MotionRefused, Rig, Scenario, TargetNotSeen, fig7_scenario

#: How often set-target mode is tried before reset gives up (targets the cameras do not see).
TARGET_TRIES = 100


class ReachEnv(gymnasium.Env):
    """One trial of the split-brain loop per episode (see the module's documentation)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        scenario: Union[None, str, Scenario] = None,
        *,
        rig: Optional[str] = None,
        reward: str = "px",
        action: str = "normalized",
        tolerance_px: float = 1.0,
        max_moves: Optional[int] = None,
        refused_penalty: float = 100.0,
        render_mode: Optional[str] = None,
        seed: Optional[int] = None,
    ) -> None:
        if reward not in ("px", "true_mm"):
            raise ValueError(f"reward: {reward!r}, expected 'px' or 'true_mm'")
        if action not in ("normalized", "rad"):
            raise ValueError(f"action: {action!r}, expected 'normalized' or 'rad'")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}, expected None or 'rgb_array'")
        if not (np.isfinite(tolerance_px) and tolerance_px >= 0):
            raise ValueError(f"tolerance_px: {tolerance_px}, expected a number >= 0")
        if not np.isfinite(refused_penalty):
            raise ValueError(f"refused_penalty: {refused_penalty}, expected a number")
        if scenario is None:
            scn = fig7_scenario()
        elif isinstance(scenario, Scenario):
            scn = scenario
        else:
            scn = Scenario.load(scenario)
        if rig is not None:
            scn = scn.replace(rig=rig)
        self.scenario = scn
        self.rig = Rig(scn, seed=seed)
        self.reward_kind = reward
        self.action_kind = action
        self.tolerance_px = float(tolerance_px)
        self.max_moves = int(max_moves) if max_moves is not None else self.rig.fine_moves + 1
        if self.max_moves < 1:
            raise ValueError(f"max_moves: {max_moves}, expected at least 1")
        self.refused_penalty = float(refused_penalty)
        self.render_mode = render_mode
        limits = self.rig.joint_limits()
        self._lo, self._hi = limits[:, 0].copy(), limits[:, 1].copy()
        if action == "normalized":
            self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float64)
        else:
            self.action_space = spaces.Box(self._lo, self._hi, dtype=np.float64)
        (w0, h0), (w1, h1) = self.rig.image_sizes()
        high = np.array([w0, h0, w1, h1] * 2, dtype=np.float64)
        self.observation_space = spaces.Box(np.zeros(8), high, dtype=np.float64)
        self._episode = 0
        self._u = np.zeros(4)
        self._v = np.zeros(4)
        self._moves = 0
        self._path: list = []

    # -- helpers -------------------------------------------------------------------------

    def _theta(self, action: Any) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (3,):
            raise ValueError(f"action: expected shape (3,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: not a finite number: {a.tolist()}")
        if self.action_kind == "normalized":
            return self._lo + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (self._hi - self._lo)
        return a

    def _obs(self) -> np.ndarray:
        return np.concatenate([self._u, self._v]).astype(np.float64)

    def _distance_px(self) -> float:
        return float(np.linalg.norm(self._u - self._v))

    def _retrace(self) -> None:
        """Back to where the episode started (the rest pose), through the poses of its moves in
        reverse: each straight path was checked and made on the way out, so the way back is the
        same paths (going straight back to rest may cross a zone the episode went around)."""
        for q in reversed(self._path[:-1]):
            self.rig.move(q)
        self._path = []

    def _reward_here(self) -> float:
        if self.reward_kind == "true_mm":
            err = self.rig.truth()["error_mm"]
            return -float(err) if err is not None else 0.0
        return -self._distance_px()

    # -- the Gymnasium API ---------------------------------------------------------------

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        self._retrace()
        if seed is not None:
            self.rig.reseed(int(seed))
        self._episode += 1
        events = self.rig.apply_events(self._episode)
        u = None
        tries = 0
        while u is None:
            tries += 1
            try:
                u = self.rig.set_target()
            except TargetNotSeen:
                if tries >= TARGET_TRIES:
                    raise
        self._u = np.asarray(u, dtype=np.float64)
        v = self.rig.look()
        seen = v is not None
        self._v = np.asarray(v, dtype=np.float64) if seen else self._u.copy()
        self._moves = 0
        self._path = [self.rig.joints()]
        info = {"seen": seen, "refused": None, "episode": self._episode, "events": events,
                "target_tries": tries}
        return self._obs(), info

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        theta = self._theta(action)
        refused = None
        seen = True
        try:
            v, joints = self.rig.move(theta)
            self._path.append(joints)
        except MotionRefused as e:
            refused = str(e)
            v = None
        if refused is None:
            seen = v is not None
            if seen:
                self._v = np.asarray(v, dtype=np.float64)
        self._moves += 1
        reward = self._reward_here()
        if refused is not None:
            reward -= self.refused_penalty
        terminated = refused is None and seen and self._distance_px() <= self.tolerance_px
        truncated = not terminated and self._moves >= self.max_moves
        info = {"seen": seen, "refused": refused, "theta": theta, "distance_px": self._distance_px()}
        return self._obs(), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode != "rgb_array":
            return None
        a, b = self.rig.images()
        h = max(a.shape[0], b.shape[0])

        def pad(img: np.ndarray) -> np.ndarray:
            out = np.zeros((h, img.shape[1]), dtype=np.uint8)
            out[: img.shape[0]] = img
            return out

        gray = np.concatenate([pad(a), pad(b)], axis=1)
        return np.repeat(gray[:, :, None], 3, axis=2)
