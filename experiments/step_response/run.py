"""Step responses of the dynamic fish's motion controller (the figures in the README).

Usage: ``python experiments/step_response/run.py``.
"""

from fishbot.sim.controller import step_response

STEPS = {
    "surge u 0 → 1.0 m/s": (1.0, 0, 0, 0),
    "surge u 0 → 1.5 m/s": (1.5, 0, 0, 0),
    "sway v 0 → 0.5 m/s": (0, 0.5, 0, 0),
    "heave w 0 → 0.5 m/s": (0, 0, 0.5, 0),
    "yaw r 0 → 0.8 rad/s": (0, 0, 0, 0.8),
}


def main() -> None:
    """Step every command axis in dynamic mode; print rise time, overshoot and error."""
    print("| step | rise time 10-90 % (s) | overshoot | error after 6 s |")
    print("|---|---:|---:|---:|")
    for name, command in STEPS.items():
        r = step_response(command)
        print(f"| {name} | {r.rise_time:.2f} | {r.overshoot:.1%} | {r.final_error:.2%} |")


if __name__ == "__main__":
    main()
