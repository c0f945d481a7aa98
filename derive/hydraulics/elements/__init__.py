"""The element types a circuit can be built of, by their name in circuit data."""
from .check_valve import CheckValve
from .controller import ArticulationController
from .flow_source import FlowSource
from .gear_pump import GearPump
from .orbitrol import Orbitrol
from .orifice import Orifice
from .priority_valve import PriorityValve
from .relief_valve import ReliefValve
from .switch_valve import SwitchValve

ELEMENT_TYPES = {cls.type: cls for cls in (
    FlowSource, GearPump, Orifice, ReliefValve, CheckValve, SwitchValve, PriorityValve, Orbitrol,
    ArticulationController)}

__all__ = ["ELEMENT_TYPES"]
