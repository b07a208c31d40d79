"""The real-time core: lifecycle, execution engine, activities, clocks, OS knobs, the logger.

Standard library only.  Everything a component *offers* (properties, ports, methods...) lives one
layer up in :mod:`deployer.interface`; this layer only knows how work is scheduled and run.
"""
