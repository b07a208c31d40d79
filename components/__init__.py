"""Ready-made components: the manual's HelloWorld, an OCL-like FileReporting, the demo's plant and controller.

They use only the public API re-exported by :mod:`deployer`, as a user's own components would.
"""
