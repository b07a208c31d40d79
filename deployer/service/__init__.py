"""Running a deployment as a service: systemd notification, watchdog gating, signals, the run loop.

Sits above :mod:`deployer.deployment` and below the CLI; stdlib only (no systemd library needed).
"""
