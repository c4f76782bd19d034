"""NaoDrawLine-v1: one episode = one line stroke by one MLMP-CPG action that also times the two joints."""

from __future__ import annotations

from cpgdraw.envs.nao_draw_line_v0 import NaoDrawLineEnv


class NaoDrawLineV1Env(NaoDrawLineEnv):
    """
    ## Description
    NaoDrawLine-v0 with the temporal side of the coordination. In v0 both joints' CPGs share one time
    course, so a stroke is straight in joint space and bows on the board (median 0.45 mm, up to 2 mm off
    its chord over random 10-45 mm lines). v1 adds two numbers to the action: rho, the log2 ratio of the
    elbow CPG's time scale to the shoulder's (its RG time constants and its pulse scaled by 2^rho), and
    delta, the delay in seconds between the two joints' pulse onsets. Still one action, one command.

    Why these two: per-line optima over 12 random lines (`python benchmarks/straight_options.py`, README)
    gave a median / 90th percentile / max chord deviation of 0.45 / 1.13 / 1.98 mm with the two alphas,
    0.17 / 0.59 / 0.67 mm with rho, 0.11 / 0.37 / 0.48 mm with delta, 0.06 / 0.19 / 0.33 mm with both;
    a quiescent "bend" chain on each joint did as well (0.07 / 0.13 / 0.24 mm) but only through two large
    bends that cancel, so small errors in a planned action cost millimetres, which an interpolated map
    cannot afford.

    ## Action Space
    `Box([-0.4, -0.4, -1, -0.1], [0.4, 0.4, 1, 0.1], (4,), float64)`:

    | Num | Action                                                  | Min  | Max | Joint         | Unit |
    |-----|---------------------------------------------------------|------|-----|---------------|------|
    | 0   | signed alpha of LShoulderRoll's CPG                     | -0.4 | 0.4 | LShoulderRoll | none |
    | 1   | signed alpha of LElbowRoll's CPG                        | -0.4 | 0.4 | LElbowRoll    | none |
    | 2   | rho: log2(elbow CPG time scale / shoulder's)            | -1   | 1   | LElbowRoll    | none |
    | 3   | delta: elbow pulse onset minus shoulder's (< 0: the shoulder's later) | -0.1 | 0.1 | both | s |

    rho = delta = 0 is v0's stroke exactly. Out-of-box actions are clipped (`info["action_clipped"]`),
    non-finite ones raise ValueError.

    ## Observation Space, Rewards, Starting State, Episode End, Reset options, Arguments
    As NaoDrawLine-v0. The reward stays -(f1 + f2) (eq 9), so that it means the same in both versions;
    straightness is measured, not rewarded: `info["straightness_mm"]` (max distance of the ink from its
    chord) and `info["chord_deviation_mm"]` (signed, at 1/4, 1/2 and 3/4 of it).

    ## Info (after step)
    As v0, plus `timing` = (rho, delta); `alpha_star` holds the two alphas.

    ## Version History
    * v1: the joints' relative timing (two more action components); v0 unchanged.
    """

    ACTION_DIM = 4
