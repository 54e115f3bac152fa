"""A controller's reading of ``policy.json`` (``chamferless export REPORT --policy``), in plain
Python with numpy and nothing of chamferless: the schema of docs/policy.md, executed.

    policy = JsonPolicy(json.load(open("out3d/policy.json")))
    cmd = policy.start(p, R)
    every sensing:  cmd = policy.command(p, R, contacts, t) or cmd

``t`` (s): the time of the sensing; without it a step's ``on_stall`` recovery never begins.

``p``: the force point (m), ``R``: the peg axes as columns, both in the hole frame (z up);
a command is ``(force, moment, fraction, step, switched)``: the force direction and M/F (m)
in the peg frame per unit force, the force fraction, the 1-based step, whether it begins.
"""

import math

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


def lean(R):
    """Lean components, tilt and yaw (rad) of the peg axes R."""
    a = R[:, 2]
    return (math.atan2(a[0], a[2]), math.atan2(a[1], a[2]), math.acos(max(-1.0, min(1.0, a[2]))),
            math.atan2(R[1, 0] - R[0, 1], R[0, 0] + R[1, 1]))


def rule_wrench(rule, R):
    """The wrench of a rule at the sensed R (peg frame, per unit force)."""
    if rule["type"] == "tilt_feedback":  # planar: M/F = m0 - k theta, theta CCW in world (x, z)
        theta = -math.atan2(R[0, 2], R[2, 2])
        m = rule["m0"] - rule["k"] * theta
        return (np.array([math.sin(rule["alpha"]), 0.0, -math.cos(rule["alpha"])]),
                np.array([0.0, -m, 0.0]))
    a = R[:, 2]  # 3-D pose rule
    if rule.get("toward") is not None:  # a fixed lean direction (a recovery's re-tilt)
        h = np.array([rule["toward"][0], rule["toward"][1], 0.0])
        axis = np.cross(h, UP)
    else:
        hz = np.array([a[0], a[1], 0.0])
        h = hz / np.linalg.norm(hz) if np.linalg.norm(hz) > 1e-9 else np.zeros(3)
        axis = np.cross(a, UP)
    f = -math.cos(rule["alpha"]) * UP + math.sin(rule["alpha"]) * h
    f /= np.linalg.norm(f)
    tilt = math.acos(max(-1.0, min(1.0, float(a[2]))))
    na = np.linalg.norm(axis)
    m = (rule["m_right"] + rule["k_lean"] * tilt) * axis / na if na > 1e-9 else np.zeros(3)
    m = m - rule["k_yaw"] * lean(R)[3] * a
    return R.T @ f, R.T @ m


def until_met(u, p, R, corners, contacts):
    """Whether a step's ``until`` holds at the sensed pose."""
    z = p[2] + corners @ R[2]
    deepest_top = float(-z.max())
    if u["kind"] == "pose":
        lx, ly, _, yaw = lean(R)
        return ((u.get("depth") is None or deepest_top >= u["depth"])
                and set(u.get("contacts", [])) <= contacts
                and (u.get("lean_below") is None or max(abs(lx), abs(ly)) < u["lean_below"])
                and (u.get("any_lean_below") is None or min(abs(lx), abs(ly)) < u["any_lean_below"])
                and (u.get("yaw_below") is None or abs(yaw) < u["yaw_below"])
                and (u.get("tilt_above") is None or lean(R)[2] >= u["tilt_above"]))
    tilt = math.acos(max(-1.0, min(1.0, float(R[2, 2]))))
    if u["kind"] == "depth":
        return deepest_top >= u["depth"]
    if u["kind"] == "low_depth":
        return float(-z.min()) >= u["depth"]
    if u["kind"] == "tilt":
        return tilt <= u["tilt_below"]
    return set(u["contacts"]) <= contacts or (u.get("or_tilt_below") is not None
                                              and tilt <= u["or_tilt_below"])


class JsonPolicy:
    def __init__(self, doc):
        assert doc["schema"] == "chamferless-policy" and doc["version"] == 1, "unknown document"
        self.steps, self.corners = doc["steps"], np.array(doc["bottom_corners"])
        self.k, self.wrench, self.rule = 0, None, None
        self.recovery, self.tries, self.window = None, 0, []  # a step's on_stall under way

    def start(self, p, R, contacts=frozenset()):
        self.k, self.recovery, self.tries, self.window = 0, None, 0, []
        self._skip(p, R, contacts)
        return self._begin(R)

    def _skip(self, p, R, contacts):
        """From step k on, skip the branch steps whose skip_when (else until) holds."""
        while self.k + 1 < len(self.steps) and self.steps[self.k]["skip_at_start"]:
            s = self.steps[self.k]
            if not until_met(s.get("skip_when") or s["until"], p, R, self.corners, set(contacts)):
                break
            self.k += 1

    def command(self, p, R, contacts=frozenset(), t=None):
        cmd = None
        now = self.recovery["move"] if self.recovery is not None else self.steps[self.k]
        if self.rule is not None:
            cmd = (*rule_wrench(self.rule, R), now["fraction"], self.k + 1, False)
        u = now["until"]
        if u is not None and (self.recovery is not None or self.k + 1 < len(self.steps)) \
                and until_met(u, p, R, self.corners, set(contacts)):
            if self.recovery is not None:
                return self._resume(p, R, contacts)
            self.k += 1
            return self._begin(R)
        return (self._watch(p, R, t, contacts) if t is not None else None) or cmd

    def _resume(self, p, R, contacts):
        """The recovery move is over: back into the policy at its resume step, as at a start."""
        self.k, self.recovery = self.recovery["resume"], None
        self._skip(p, R, contacts)
        return self._begin(R)

    def _watch(self, p, R, t, contacts):
        """A step's on_stall: the force point still for its window while the peg is above.
        A recovery move that is itself still for the window ends, and the policy resumes."""
        if self.recovery is not None:
            return self._resume(p, R, contacts) if self._still(p, t, self.recovery) else None
        rec = self.steps[self.k].get("on_stall")
        if rec is None or self.tries >= rec["tries"]:
            return None
        if float(-(p[2] + self.corners @ R[2]).max()) >= rec["above"]:
            self.window = []
            return None
        if not self._still(p, t, rec):
            return None
        self.recovery, self.tries, self.window = rec, self.tries + 1, []
        return self._begin(R, rec["move"])

    def _still(self, p, t, rec):
        """Whether the force point moved less than rec["still"] over the last window."""
        self.window = [(s, q) for s, q in self.window if t - s <= rec["window"] + 1e-9]
        self.window.append((t, np.array(p, float)))
        t0, p0 = self.window[0]
        return t - t0 >= rec["window"] - 1e-9 and max(
            np.linalg.norm(q - p0) for _, q in self.window) < rec["still"]

    def _begin(self, R, s=None):
        if s is None:
            s, self.window = self.steps[self.k], []
        rule = s.get("rule")
        if rule is None:
            f, m = np.array(s["wrench"]["force"]), np.array(s["wrench"]["moment"])
        else:
            f, m = rule_wrench(rule, R)
        self.rule = rule if rule is not None and rule["continuous"] else None
        return f, m, s["fraction"], self.k + 1, True
