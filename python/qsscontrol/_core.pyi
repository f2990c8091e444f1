"""
qsscontrol C++ core: executor, QSS2, plants, controller
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AutopilotIndices', 'ControlLawError', 'ControllerChoice', 'Ekf', 'EkfConfig', 'EstimationSettings', 'EstimatorConfig', 'EventKind', 'FilterRunConfig', 'FilterRunResult', 'GaussMarkovConfig', 'GuidanceConfig', 'Horizon', 'Innovation', 'InputFault', 'LinearPlant', 'LotkaVolterra', 'Measurement', 'MemoryBudgetError', 'ModelDomainError', 'NpsAuv', 'ObjectiveSpec', 'OceanCurrent', 'OceanCurrentConfig', 'PidAutopilot', 'PidAutopilotConfig', 'Plant', 'PlantConfig', 'PythonPlant', 'Reallocation', 'ReferenceChange', 'Remus100', 'Scenario', 'ScenarioRun', 'ScenarioValueError', 'SensorConfig', 'SensorSuite', 'SensorSuiteConfig', 'SimulationError', 'SlidingModeChannelConfig', 'SmcAutopilot', 'SmcAutopilotConfig', 'SpeedLoopConfig', 'TruthConfig', 'VanDerPol', 'Waypoint', 'adaptive_horizons', 'complete_scenario', 'controller_default_gains', 'controller_gain_names', 'controller_gain_table', 'controller_kind_info', 'controller_kinds', 'default_memory_budget', 'default_sensor', 'gamma', 'gamma_exact', 'make_plant', 'memory_budget_origin', 'npsauv_in_current', 'paper_scenario', 'physical_memory', 'pid_law_config', 'plant_descriptor', 'plant_models', 'plant_trim', 'qss_methods', 'register_controller_kind', 'register_plant_model', 'resolve_controller_gains', 'run_filter', 'run_scenario', 'run_with_controller', 'run_with_python_law', 'scenario_limits', 'sensor_kinds', 'set_controller_kind_factory', 'simremus100_pid_gains', 'simulate', 'ssa', 'validate_plant_config', 'validate_scenario']
class ModelDomainError(ValueError):
    """
    A plant evaluated outside its model's domain (a ValueError), e.g. the NPS AUV II at u = 0; the message names the condition, and in a run the time and the state.
    """
class SimulationError(RuntimeError):
    """
    A simulation that cannot go on (a RuntimeError): non-finite derivatives, or a solution diverging past the doubles; the message names the time and the state.
    """
class MemoryBudgetError(SimulationError):
    """
    A run whose memory (samples, recorded events) would exceed the memory budget (a SimulationError); the message names the keys to change and the estimate.
    """
class EventKind:
    """
    The kinds of executor events, each with its own counter.
    
    Members:
    
      integrator
    
      input
    
      time
    
      controller
    
      sample
    """
    __members__: typing.ClassVar[dict[str, EventKind]]
    controller: typing.ClassVar[EventKind]
    input: typing.ClassVar[EventKind]
    integrator: typing.ClassVar[EventKind]
    sample: typing.ClassVar[EventKind]
    time: typing.ClassVar[EventKind]
    @typing.overload
    def __eq__(self, other: EventKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: EventKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Plant:
    """
    A model xdot = f(x, u).
    """
    def dependency_pattern(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, n]"]:
        """
        Boolean (n, n + m) matrix: entry (j, k) is True when f_j depends on z_k, z = [x; u]. Declared by the plant, or probed around (x, u).
        """
    def derivatives(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ...) -> numpy.ndarray:
        """
        f(x, u) for one point (1-D arrays) or many (arrays of shape (N, n) and (N, m) or (m,)).
        """
    def jacobian(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> tuple:
        """
        (A, B) = (df/dx, df/du) at (x, u): exact where the plant has a Jacobian, central differences otherwise.
        """
    def safe_envelope(self) -> list:
        """
        The plant's safe envelope: a list of (state, lower, upper, description); a run is safe while lower <= state <= upper (bounds may be infinite).
        """
    @property
    def has_jacobian(self) -> bool:
        ...
    @property
    def input_names(self) -> list[str]:
        ...
    @property
    def n_inputs(self) -> int:
        ...
    @property
    def n_states(self) -> int:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def state_names(self) -> list[str]:
        ...
class VanDerPol(Plant):
    """
    Van der Pol oscillator: x1' = x2, x2' = mu (1 - x1^2) x2 - x1.
    """
    def __init__(self, mu: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def mu(self) -> float:
        ...
class LotkaVolterra(Plant):
    """
    Lotka-Volterra: x1' = a x1 - b x1 x2, x2' = c x1 x2 - d x2.
    """
    def __init__(self, a: typing.SupportsFloat | typing.SupportsIndex = 0.1, b: typing.SupportsFloat | typing.SupportsIndex = 0.1, c: typing.SupportsFloat | typing.SupportsIndex = 0.1, d: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> None:
        ...
class LinearPlant(Plant):
    """
    x' = A x + B u.
    """
    def __init__(self, A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None) -> None:
        ...
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class PythonPlant(Plant):
    """
    A plant whose f(x, u) -> xdot (and optionally jacobian(x, u) -> (A, B)) are Python callables on numpy arrays. Slow, for prototyping.
    """
    def __init__(self, f: collections.abc.Callable, n_states: typing.SupportsInt | typing.SupportsIndex, n_inputs: typing.SupportsInt | typing.SupportsIndex = 0, jacobian: collections.abc.Callable | None = None, state_names: collections.abc.Sequence[str] | None = None, input_names: collections.abc.Sequence[str] | None = None, name: str = 'PythonPlant') -> None:
        ...
class NpsAuv(Plant):
    """
    NPS AUV II (Healey and Lienard 1993) exactly as the classic MSS toolbox function npsauv.m
    computes it (12 states, 6 inputs).
    
    States: [u, v, w, p, q, r, x, y, z, phi, theta, psi] in m/s, rad/s, m (NED, z down), rad.
    Inputs, in the paper's order: [delta_r, delta_s, delta_b, delta_bs, delta_bp, n] in rad and rpm.
    npsauv.m itself takes delta_bp BEFORE delta_bs; see inputs_from_toolbox_order().
    
    f clips the planes to +-20 deg and n to +-1500 rpm (saturation_lower/upper); the controller
    limits are planes +-20 deg and n in [0, 1500] rpm (input_lower/upper). The Jacobian is exact
    (forward-mode dual numbers). Outside the model's domain (u = 0, theta = +-pi/2, a strongly
    reversed propeller, zero cross-flow speed at a strip) evaluation raises ModelDomainError.
    
    variant: "toolbox" (default, npsauv.m as it is) or "corrected_crossflow" (heave and pitch
    cross-flow drag oppose the local flow, like sway and yaw). See docs/npsauv.md.
    """
    PLANE_LIMIT: typing.ClassVar[float] = 0.3490658503988659
    SHAFT_SPEED_LIMIT: typing.ClassVar[float] = 1500.0
    TRIM_RPM_PER_SPEED: typing.ClassVar[float] = 795.7747154594767
    inverse_mass_matrix: typing.ClassVar[numpy.ndarray]
    variant_names: typing.ClassVar[list] = ['toolbox', 'corrected_crossflow']
    @staticmethod
    def default_dq_min(dq_rel: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
        """
        Per-state quantum floor 1e-3 * dq_rel * state_scales(): the relative quantum vanishes where a state crosses zero.
        """
    @staticmethod
    def inputs_from_toolbox_order(ui: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [r, s, b, bp, bs, n] (npsauv.m) -> [r, s, b, bs, bp, n] (this class).
        """
    @staticmethod
    def inputs_to_toolbox_order(u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [r, s, b, bs, bp, n] (this class) -> [r, s, b, bp, bs, n] (npsauv.m).
        """
    @staticmethod
    def state_scales() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
        """
        Typical state magnitudes in their own units (1 m/s, 0.1 rad/s, 10 m, 1 rad).
        """
    @staticmethod
    def trim_rpm(u: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Shaft speed (rpm) for which surge speed u (m/s) is straight level trim: 2500 u / pi.
        """
    def __init__(self, variant: str = 'toolbox') -> None:
        """
        NpsAuv(variant='toolbox'); ValueError for an unknown variant name.
        """
    def __repr__(self) -> str:
        ...
    def crossflow_forces(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        The cross-flow drag parts [Y, Z, M, N] of the generalized forces, with the sign they enter with in this variant.
        """
    def generalized_forces(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Body-axis forces and moments [X, Y, Z, K, M, N] (N, N m); udot..rdot = inverse_mass_matrix @ these.
        """
    @property
    def input_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Controller lower limits: planes -20 deg, n 0 rpm.
        """
    @property
    def input_units(self) -> list[str]:
        """
        Units of the inputs: rad for the planes, rpm for n.
        """
    @property
    def input_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Controller upper limits: planes +20 deg, n 1500 rpm.
        """
    @property
    def saturation_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Lower clip applied inside f: planes -20 deg, n -1500 rpm.
        """
    @property
    def saturation_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Upper clip applied inside f: planes +20 deg, n +1500 rpm.
        """
    @property
    def state_units(self) -> list[str]:
        """
        Units of the states: m/s, rad/s, m, rad.
        """
    @property
    def variant(self) -> str:
        """
        'toolbox' or 'corrected_crossflow'.
        """
class Remus100(Plant):
    """
    REMUS 100 AUV exactly as the MSS toolbox's remus100.m computes it (Fossen; Allen et al. 2000),
    Euler-angle form, with the toolbox's ocean current.
    
    States: [u, v, w, p, q, r, x, y, z, phi, theta, psi] in m/s, rad/s, m (NED, z down), rad.
    Inputs: [delta_r, delta_s, n]: rudder and stern planes (rad), propeller speed (rpm).
    
    current_speed Vc (m/s, >= 0) flows towards the NED direction current_direction betaVc (rad);
    current_vertical w_c (m/s) is positive down. f clips the planes to +-20 deg and n to +-1525 rpm
    (saturation_lower/upper). The Jacobian is exact (forward-mode dual numbers). Outside the
    model's domain (theta = +-pi/2, u + v^2 < 0 where the toolbox's surge damping turns complex,
    and for the Jacobian u + v^2 = 0 and u_r = w_r = 0) evaluation raises ModelDomainError.
    See docs/remus100.md.
    """
    PLANE_LIMIT: typing.ClassVar[float] = 0.3490658503988659
    SHAFT_SPEED_LIMIT: typing.ClassVar[float] = 1525.0
    mass_matrix: typing.ClassVar[numpy.ndarray]
    def __init__(self, current_speed: typing.SupportsFloat | typing.SupportsIndex = 0.0, current_direction: typing.SupportsFloat | typing.SupportsIndex = 0.0, current_vertical: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Remus100(current_speed=0.0, current_direction=0.0, current_vertical=0.0); ValueError for a negative or non-finite value.
        """
    def __repr__(self) -> str:
        ...
    def generalized_forces(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g (N, N m): udot..rdot = Dnu_c + solve(mass_matrix, these).
        """
    @property
    def current_direction(self) -> float:
        """
        betaVc (rad), NED direction the current flows towards.
        """
    @property
    def current_speed(self) -> float:
        """
        Vc (m/s).
        """
    @property
    def current_vertical(self) -> float:
        """
        w_c (m/s), positive down.
        """
    @property
    def input_units(self) -> list[str]:
        """
        Units of the inputs: rad for the fins, rpm for n.
        """
    @property
    def saturation_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Lower clip applied inside f: fins -20 deg, n -1525 rpm.
        """
    @property
    def saturation_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Upper clip applied inside f: fins +20 deg, n +1525 rpm.
        """
    @property
    def state_units(self) -> list[str]:
        """
        Units of the states: m/s, rad/s, m, rad.
        """
class ScenarioValueError(ValueError):
    pass
class PlantConfig:
    """
    The [plant] table: model, variant, named parameters.
    """
    model: str
    variant: str
    def __init__(self) -> None:
        ...
    @property
    def parameters(self) -> dict[str, float]:
        ...
    @parameters.setter
    def parameters(self, arg0: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class ObjectiveSpec:
    name: str
    def __init__(self) -> None:
        ...
    @property
    def actuators(self) -> list[str]:
        ...
    @actuators.setter
    def actuators(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def references(self) -> list[float]:
        ...
    @references.setter
    def references(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def states(self) -> list[str]:
        ...
    @states.setter
    def states(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def weights(self) -> list[float]:
        ...
    @weights.setter
    def weights(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class ReferenceChange:
    objective: str
    state: str
    def __init__(self) -> None:
        ...
    @property
    def time(self) -> float:
        ...
    @time.setter
    def time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def value(self) -> float:
        ...
    @value.setter
    def value(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class InputFault:
    input: str
    def __init__(self) -> None:
        ...
    @property
    def time(self) -> float:
        ...
    @time.setter
    def time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def value(self) -> float:
        ...
    @value.setter
    def value(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Reallocation:
    objective: str
    def __init__(self) -> None:
        ...
    @property
    def actuators(self) -> list[str]:
        ...
    @actuators.setter
    def actuators(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def time(self) -> float:
        ...
    @time.setter
    def time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Waypoint:
    def __init__(self) -> None:
        ...
    @property
    def speed(self) -> float:
        ...
    @speed.setter
    def speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def z(self) -> float:
        ...
    @z.setter
    def z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Horizon:
    policy: str
    def __init__(self) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_length(self) -> float:
        ...
    @max_length.setter
    def max_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GuidanceConfig:
    def __init__(self) -> None:
        ...
    @property
    def acceptance_radius(self) -> float:
        ...
    @acceptance_radius.setter
    def acceptance_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def crab_gain(self) -> float:
        ...
    @crab_gain.setter
    def crab_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lookahead(self) -> float:
        ...
    @lookahead.setter
    def lookahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def waypoints(self) -> list[Waypoint]:
        ...
    @waypoints.setter
    def waypoints(self, arg1: collections.abc.Sequence[Waypoint]) -> None:
        ...
class ControllerChoice:
    """
    The [controller] kind (odc, pid, smc, mpc) and its flat gains (a dict, copied).
    """
    kind: str
    def __init__(self) -> None:
        ...
    @property
    def gains(self) -> dict[str, float]:
        ...
    @gains.setter
    def gains(self, arg0: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class Scenario:
    """
    A closed-loop scenario as the core holds it (cpp/scenario.hpp).
    """
    controller: ControllerChoice
    envelope_guard: bool
    gradient: str
    guidance: GuidanceConfig
    horizon: Horizon
    method: str
    on_violation: str
    plant: PlantConfig
    profile: bool
    def __init__(self) -> None:
        ...
    @property
    def P(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @P.setter
    def P(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def boundary_layer(self) -> float:
        ...
    @boundary_layer.setter
    def boundary_layer(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dq_min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @dq_min.setter
    def dq_min(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def dq_rel(self) -> float:
        ...
    @dq_rel.setter
    def dq_rel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def estimation(self) -> EstimationSettings:
        """
        [truth], [current], [sensors.<name>], [estimator] (none: the paper's loop).
        """
    @estimation.setter
    def estimation(self, arg0: EstimationSettings) -> None:
        ...
    @property
    def faults(self) -> list[InputFault]:
        ...
    @faults.setter
    def faults(self, arg1: collections.abc.Sequence[InputFault]) -> None:
        ...
    @property
    def guard_lookahead(self) -> float:
        ...
    @guard_lookahead.setter
    def guard_lookahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @lower.setter
    def lower(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def objectives(self) -> list[ObjectiveSpec]:
        ...
    @objectives.setter
    def objectives(self, arg1: collections.abc.Sequence[ObjectiveSpec]) -> None:
        ...
    @property
    def rate_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @rate_limit.setter
    def rate_limit(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def reallocations(self) -> list[Reallocation]:
        ...
    @reallocations.setter
    def reallocations(self, arg1: collections.abc.Sequence[Reallocation]) -> None:
        ...
    @property
    def reference_changes(self) -> list[ReferenceChange]:
        ...
    @reference_changes.setter
    def reference_changes(self, arg1: collections.abc.Sequence[ReferenceChange]) -> None:
        ...
    @property
    def sample_period(self) -> float:
        ...
    @sample_period.setter
    def sample_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def series_terms(self) -> int:
        ...
    @series_terms.setter
    def series_terms(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def t_end(self) -> float:
        ...
    @t_end.setter
    def t_end(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @u0.setter
    def u0(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def u_f(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @u_f.setter
    def u_f(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @upper.setter
    def upper(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def x0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @x0.setter
    def x0(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
class ScenarioRun:
    """
    A closed-loop run advanced in pieces (for progress reports). One thread at a time: a call while another thread advances it raises RuntimeError.
    """
    def __init__(self, scenario: Scenario, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def advance(self, until: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Runs every event up to min(until, t_end); returns the time reached.
        """
    def result(self) -> dict:
        """
        The result (its arrays moved out of the run, no copy); the run cannot go on afterwards.
        """
    @property
    def now(self) -> float:
        ...
    @property
    def t_end(self) -> float:
        ...
class AutopilotIndices:
    """
    Where a baseline law reads the state and writes the inputs (-1: input not driven).
    """
    def __init__(self) -> None:
        ...
    @property
    def depth(self) -> int:
        ...
    @depth.setter
    def depth(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def heading(self) -> int:
        ...
    @heading.setter
    def heading(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def heave(self) -> int:
        ...
    @heave.setter
    def heave(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def n_inputs(self) -> int:
        ...
    @n_inputs.setter
    def n_inputs(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def n_states(self) -> int:
        ...
    @n_states.setter
    def n_states(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch(self) -> int:
        ...
    @pitch.setter
    def pitch(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_rate(self) -> int:
        ...
    @pitch_rate.setter
    def pitch_rate(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def propeller(self) -> int:
        ...
    @propeller.setter
    def propeller(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rudder(self) -> int:
        ...
    @rudder.setter
    def rudder(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stern(self) -> int:
        ...
    @stern.setter
    def stern(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def surge(self) -> int:
        ...
    @surge.setter
    def surge(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_rate(self) -> int:
        ...
    @yaw_rate.setter
    def yaw_rate(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SpeedLoopConfig:
    """
    Propeller: rate-limited move towards feedforward + kp (u_ref - u) + ki int(u_ref - u).
    """
    toolbox_dither: bool
    def __init__(self) -> None:
        ...
    @property
    def feedforward(self) -> float:
        ...
    @feedforward.setter
    def feedforward(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial(self) -> float:
        ...
    @initial.setter
    def initial(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ki(self) -> float:
        ...
    @ki.setter
    def ki(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp(self) -> float:
        ...
    @kp.setter
    def kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def limit(self) -> float:
        ...
    @limit.setter
    def limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate_per_step(self) -> float:
        ...
    @rate_per_step.setter
    def rate_per_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PidAutopilotConfig:
    """
    Gains and limits of the PID autopilots (defaults: SIMremus100.m's values, with conditional-integration anti-windup).
    """
    anti_windup: bool
    indices: AutopilotIndices
    speed: SpeedLoopConfig
    @staticmethod
    def simremus100() -> PidAutopilotConfig:
        """
        SIMremus100.m method 1 exactly: no anti-windup, the toolbox's dithering propeller ramp.
        """
    def __init__(self) -> None:
        ...
    def check(self) -> None:
        """
        ValueError naming the field for a bad value.
        """
    @property
    def depth_filter_omega(self) -> float:
        ...
    @depth_filter_omega.setter
    def depth_filter_omega(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_gradient_gain(self) -> float:
        ...
    @depth_gradient_gain.setter
    def depth_gradient_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_integral_time(self) -> float:
        ...
    @depth_integral_time.setter
    def depth_integral_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_kp(self) -> float:
        ...
    @depth_kp.setter
    def depth_kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_kd(self) -> float:
        ...
    @heading_kd.setter
    def heading_kd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_lambda(self) -> float:
        ...
    @heading_lambda.setter
    def heading_lambda(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_ref_omega(self) -> float:
        ...
    @heading_ref_omega.setter
    def heading_ref_omega(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_ref_rate_limit(self) -> float:
        ...
    @heading_ref_rate_limit.setter
    def heading_ref_rate_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_ref_zeta(self) -> float:
        ...
    @heading_ref_zeta.setter
    def heading_ref_zeta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def nomoto_gain(self) -> float:
        ...
    @nomoto_gain.setter
    def nomoto_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def nomoto_time(self) -> float:
        ...
    @nomoto_time.setter
    def nomoto_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_command_limit(self) -> float:
        ...
    @pitch_command_limit.setter
    def pitch_command_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_kd(self) -> float:
        ...
    @pitch_kd.setter
    def pitch_kd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_ki(self) -> float:
        ...
    @pitch_ki.setter
    def pitch_ki(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_kp(self) -> float:
        ...
    @pitch_kp.setter
    def pitch_kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rudder_limit(self) -> float:
        ...
    @rudder_limit.setter
    def rudder_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rudder_sign(self) -> float:
        ...
    @rudder_sign.setter
    def rudder_sign(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def steep_ratio(self) -> float:
        ...
    @steep_ratio.setter
    def steep_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stern_limit(self) -> float:
        ...
    @stern_limit.setter
    def stern_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stern_sign(self) -> float:
        ...
    @stern_sign.setter
    def stern_sign(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PidAutopilot:
    """
    PID autopilots in the structure of the MSS toolbox's SIMremus100.m (method 1): heading reference
    model and integral PID on the rudder, low-pass depth command, gradient pitch command and pitch PID
    on the stern plane, rate-limited propeller. Sampled data: call step() once per config.period.
    """
    def __init__(self, config: PidAutopilotConfig) -> None:
        ...
    def reset(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Start from state x (heading reference at x's heading, integrators at 0).
        """
    def set_references(self, depth: typing.SupportsFloat | typing.SupportsIndex, heading: typing.SupportsFloat | typing.SupportsIndex, speed: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Depth (m), heading (rad), surge speed (m/s, used by a speed PI).
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One sample: the input vector to hold for one period (u's other entries copied, or 0).
        """
    @property
    def config(self) -> PidAutopilotConfig:
        ...
    @property
    def depth_command(self) -> float:
        """
        z_d used in the last step (m).
        """
    @property
    def heading_reference(self) -> float:
        """
        psi_d after the last step.
        """
    @property
    def pitch_command(self) -> float:
        """
        theta_d after the last step (rad).
        """
    @property
    def propeller(self) -> float:
        """
        n after the last step (rpm).
        """
    @property
    def steps(self) -> int:
        ...
    @property
    def yaw_acceleration_reference(self) -> float:
        ...
    @property
    def yaw_rate_reference(self) -> float:
        """
        r_d after the last step.
        """
class SlidingModeChannelConfig:
    """
    One plane of the sliding-mode autopilot: u = input_trim - k.x_tilde - (eta / s_dot_b) tanh(s.x_tilde / phi), clamped to +-limit.
    """
    def __init__(self) -> None:
        ...
    @property
    def error_limit(self) -> list[float]:
        ...
    @error_limit.setter
    def error_limit(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def eta(self) -> float:
        ...
    @eta.setter
    def eta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def input(self) -> int:
        ...
    @input.setter
    def input(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def input_trim(self) -> float:
        ...
    @input_trim.setter
    def input_trim(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k(self) -> list[float]:
        ...
    @k.setter
    def k(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def limit(self) -> float:
        ...
    @limit.setter
    def limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def phi(self) -> float:
        ...
    @phi.setter
    def phi(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference_slot(self) -> int:
        ...
    @reference_slot.setter
    def reference_slot(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def s(self) -> list[float]:
        ...
    @s.setter
    def s(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def s_dot_b(self) -> float:
        ...
    @s_dot_b.setter
    def s_dot_b(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def states(self) -> list[int]:
        ...
    @states.setter
    def states(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def trim(self) -> list[float]:
        ...
    @trim.setter
    def trim(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def wrap(self) -> list[bool]:
        ...
    @wrap.setter
    def wrap(self, arg0: collections.abc.Sequence[bool]) -> None:
        ...
class SmcAutopilotConfig:
    """
    Sliding-mode autopilot: steering, diving, speed.
    """
    anti_windup: bool
    diving: SlidingModeChannelConfig
    speed: SpeedLoopConfig
    steering: SlidingModeChannelConfig
    def __init__(self) -> None:
        ...
    def check(self) -> None:
        """
        ValueError naming the field for a bad value.
        """
    @property
    def n_inputs(self) -> int:
        ...
    @n_inputs.setter
    def n_inputs(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def n_states(self) -> int:
        ...
    @n_states.setter
    def n_states(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def propeller(self) -> int:
        ...
    @propeller.setter
    def propeller(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def surge(self) -> int:
        ...
    @surge.setter
    def surge(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SmcAutopilot:
    """
    Sliding-mode autopilots after Healey and Lienard (1993): per plane, a linear state feedback that
    places the linearised subsystem's poles (one at zero) and a boundary-layer switching term on the
    sliding surface s (the left eigenvector of the zero pole). Sampled data: step() once per period.
    """
    def __init__(self, config: SmcAutopilotConfig) -> None:
        ...
    def reset(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def set_references(self, depth: typing.SupportsFloat | typing.SupportsIndex, heading: typing.SupportsFloat | typing.SupportsIndex, speed: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One sample: the input vector to hold for one period (u's other entries copied, or 0).
        """
    @property
    def config(self) -> SmcAutopilotConfig:
        ...
    @property
    def diving_sigma(self) -> float:
        ...
    @property
    def propeller(self) -> float:
        ...
    @property
    def steering_sigma(self) -> float:
        ...
    @property
    def steps(self) -> int:
        ...
class GaussMarkovConfig:
    """
    One channel of the ocean current: V_{k+1} = a V_k + (1 - a) mean + noise_std n_k, clipped to [lower, upper].
    """
    def __init__(self, initial: typing.SupportsFloat | typing.SupportsIndex = 0.0, mean: typing.SupportsFloat | typing.SupportsIndex = 0.0, time_constant: typing.SupportsFloat | typing.SupportsIndex = ..., noise_std: typing.SupportsFloat | typing.SupportsIndex = 0.0, lower: typing.SupportsFloat | typing.SupportsIndex = ..., upper: typing.SupportsFloat | typing.SupportsIndex = ...) -> None:
        ...
    @property
    def initial(self) -> float:
        ...
    @initial.setter
    def initial(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lower(self) -> float:
        ...
    @lower.setter
    def lower(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mean(self) -> float:
        ...
    @mean.setter
    def mean(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_std(self) -> float:
        ...
    @noise_std.setter
    def noise_std(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def time_constant(self) -> float:
        ...
    @time_constant.setter
    def time_constant(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def upper(self) -> float:
        ...
    @upper.setter
    def upper(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class OceanCurrentConfig:
    """
    Ocean current as SIMremus100.m generates it.
    """
    class Mode:
        """
        Members:
        
          CONSTANT
        
          GAUSS_MARKOV
        """
        CONSTANT: typing.ClassVar[OceanCurrentConfig.Mode]
        GAUSS_MARKOV: typing.ClassVar[OceanCurrentConfig.Mode]
        __members__: typing.ClassVar[dict[str, OceanCurrentConfig.Mode]]
        @typing.overload
        def __eq__(self, other: OceanCurrentConfig.Mode) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: OceanCurrentConfig.Mode) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    class Discretisation:
        """
        Members:
        
          EXACT
        
          EULER
        """
        EULER: typing.ClassVar[OceanCurrentConfig.Discretisation]
        EXACT: typing.ClassVar[OceanCurrentConfig.Discretisation]
        __members__: typing.ClassVar[dict[str, OceanCurrentConfig.Discretisation]]
        @typing.overload
        def __eq__(self, other: OceanCurrentConfig.Discretisation) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: OceanCurrentConfig.Discretisation) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    direction: GaussMarkovConfig
    discretisation: OceanCurrentConfig.Discretisation
    mode: OceanCurrentConfig.Mode
    speed: GaussMarkovConfig
    def __init__(self) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def step(self) -> float:
        ...
    @step.setter
    def step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vertical(self) -> float:
        ...
    @vertical.setter
    def vertical(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class OceanCurrent:
    def __init__(self, config: OceanCurrentConfig, key_prefix: str = 'current') -> None:
        """
        ValueError naming the key for a bad configuration.
        """
    def advance_to(self, t: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def sequence(self, steps: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        The next `steps` values as a (steps, 2) array of [speed, direction].
        """
    def step(self) -> None:
        ...
    @property
    def direction(self) -> float:
        ...
    @property
    def speed(self) -> float:
        ...
    @property
    def time(self) -> float:
        ...
    @property
    def vertical(self) -> float:
        ...
class SensorConfig:
    kind: str
    name: str
    def __init__(self) -> None:
        ...
    @property
    def bias_walk(self) -> list[float]:
        ...
    @bias_walk.setter
    def bias_walk(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def dropouts(self) -> list[tuple[float, float]]:
        """
        [(begin, end), ...] in s: no samples in [begin, end).
        """
    @dropouts.setter
    def dropouts(self, arg1: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> None:
        ...
    @property
    def noise_std(self) -> list[float]:
        ...
    @noise_std.setter
    def noise_std(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def offset(self) -> float:
        ...
    @offset.setter
    def offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate(self) -> float:
        ...
    @rate.setter
    def rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def states(self) -> list[str]:
        ...
    @states.setter
    def states(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
class SensorSuiteConfig:
    def __init__(self, sensors: collections.abc.Sequence[SensorConfig] = [], seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sensors(self) -> list[SensorConfig]:
        ...
    @sensors.setter
    def sensors(self, arg0: collections.abc.Sequence[SensorConfig]) -> None:
        ...
class Measurement:
    def H(self, n_states: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def bias_states(self) -> list[int]:
        ...
    @property
    def r(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def sensors(self) -> list[int]:
        ...
    @property
    def states(self) -> list[int]:
        ...
    @property
    def time(self) -> float:
        ...
    @property
    def y(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class SensorSuite:
    def __init__(self, config: SensorSuiteConfig, state_names: collections.abc.Sequence[str], angle_states: collections.abc.Sequence[bool], key: str = 'sensors') -> None:
        ...
    def next_time(self) -> float:
        ...
    def sample(self, x_true: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> Measurement:
        ...
    def sensor_names(self) -> list[str]:
        ...
class EkfConfig:
    def __init__(self) -> None:
        ...
    @property
    def P0_diagonal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @P0_diagonal.setter
    def P0_diagonal(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def Q_diagonal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @Q_diagonal.setter
    def Q_diagonal(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def max_step(self) -> float:
        ...
    @max_step.setter
    def max_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @x0.setter
    def x0(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
class Innovation:
    @property
    def S_diagonal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def dimension(self) -> int:
        ...
    @property
    def nis(self) -> float:
        ...
    @property
    def nu(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def time(self) -> float:
        ...
class Ekf:
    """
    Continuous-discrete EKF on the plant's exact Jacobian (docs/estimation.md).
    """
    def __init__(self, plant: Plant, config: EkfConfig, t0: typing.SupportsFloat | typing.SupportsIndex = 0.0, key: str = 'estimator') -> None:
        ...
    def nees(self, x_true: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> float:
        ...
    def predict(self, t: typing.SupportsFloat | typing.SupportsIndex, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def update(self, measurement: Measurement) -> Innovation:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def time(self) -> float:
        ...
class FilterRunConfig:
    ekf: EkfConfig
    estimate_biases: bool
    sensors: SensorSuiteConfig
    def __init__(self) -> None:
        ...
    @property
    def bias_P0(self) -> float:
        ...
    @bias_P0.setter
    def bias_P0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        ...
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def output_step(self) -> float:
        ...
    @output_step.setter
    def output_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def truth_step(self) -> float:
        ...
    @truth_step.setter
    def truth_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @u.setter
    def u(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def x0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @x0.setter
    def x0(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
class FilterRunResult:
    @property
    def errors(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def nees(self) -> list[float]:
        ...
    @property
    def nis(self) -> list[float]:
        ...
    @property
    def nis_dimension(self) -> list[int]:
        ...
    @property
    def sigmas(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def state_dimension(self) -> int:
        ...
    @property
    def state_names(self) -> list[str]:
        ...
    @property
    def times(self) -> list[float]:
        ...
    @property
    def update_times(self) -> list[float]:
        ...
class TruthConfig:
    """
    How the truth differs from the controller's model ([truth]).
    """
    def __init__(self) -> None:
        ...
    @property
    def ballast(self) -> float:
        ...
    @ballast.setter
    def ballast(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ballast_position(self) -> list[float]:
        ...
    @ballast_position.setter
    def ballast_position(self, arg1: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def damping_scale(self) -> float:
        ...
    @damping_scale.setter
    def damping_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def input_bias(self) -> dict[str, float]:
        ...
    @input_bias.setter
    def input_bias(self, arg0: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def step(self) -> float:
        ...
    @step.setter
    def step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class EstimatorConfig:
    """
    The [estimator] table: the state source and the EKF.
    """
    injection: str
    source: str
    def __init__(self) -> None:
        ...
    @property
    def P0(self) -> list[float]:
        ...
    @P0.setter
    def P0(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def Q(self) -> list[float]:
        ...
    @Q.setter
    def Q(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def max_step(self) -> float:
        ...
    @max_step.setter
    def max_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def true_period(self) -> float:
        ...
    @true_period.setter
    def true_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class EstimationSettings:
    """
    [truth], [current], [sensors.<name>] and [estimator] of a scenario.
    """
    current: OceanCurrentConfig
    estimator: EstimatorConfig
    has_current: bool
    has_estimator: bool
    has_truth: bool
    sensors: SensorSuiteConfig
    truth: TruthConfig
    def __init__(self) -> None:
        ...
    def enabled(self) -> bool:
        ...
class ControlLawError(SimulationError):
    pass
def adaptive_horizons(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], term_states: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]], actuator_sets: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]], length: typing.SupportsFloat | typing.SupportsIndex, max_length: typing.SupportsFloat | typing.SupportsIndex) -> list[float]:
    """
    The adaptive policy's tau per objective for the linear model (A, B).
    """
def complete_scenario(scenario: Scenario) -> Scenario:
    """
    The scenario with what it leaves out (empty u0, u_f, limits, P, dq_min) taken from its plant's descriptor: u0 = trim(x0), u_f = trim(x0 with every reference in its state).
    """
def controller_default_gains(kind: str, plant_model: str) -> dict[str, float]:
    """
    The tuned gains of a kind for a plant model (docs/baselines.md); ValueError without defaults.
    """
def controller_gain_names(kind: str) -> list[str]:
    """
    The gain names of a controller kind.
    """
def controller_gain_table(kind: str) -> list:
    """
    The gain table of a controller kind: one dict per gain (name, default (None: the vehicle's tuned value or the scenario's), rule, rule_text as the messages say it, doc), in the table's order. ValueError for an unknown kind.
    """
def controller_kind_info(kind: str) -> dict:
    """
    A controller kind's flags: name, description, sampled (a sampled-data law; False: the loop's own ODC), needs_python (its law is Python's, its settings Python's table), has_factory (it can run now).
    """
def controller_kinds() -> list[str]:
    """
    The controller kinds a scenario can choose, in registration order: odc, pid, smc, mpc and any registered since.
    """
def default_memory_budget() -> int:
    """
    The memory budget of a run when none is given, in bytes: QSSCONTROL_MEMORY_BUDGET, else a quarter of the physical memory.
    """
def default_sensor(kind: str, key: str = '') -> SensorConfig:
    """
    The data-sheet defaults of a sensor kind (docs/estimation.md).
    """
def gamma(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], tau: typing.SupportsFloat | typing.SupportsIndex, terms: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Gamma(tau) = sum_{k<terms} A^k tau^(k+1)/(k+1)! B.
    """
def gamma_exact(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], tau: typing.SupportsFloat | typing.SupportsIndex, E: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Gamma(tau) = int_0^tau e^{A s} ds B (or E Gamma) by the controller's scaling and squaring.
    """
def make_plant(plant: PlantConfig) -> Plant:
    """
    The plant model of a scenario's PlantConfig (e.g. for its exact Jacobian).
    """
def memory_budget_origin() -> str:
    """
    Where the default memory budget comes from, for messages.
    """
def npsauv_in_current(current_speed: typing.SupportsFloat | typing.SupportsIndex, current_direction: typing.SupportsFloat | typing.SupportsIndex = 0.0, current_vertical: typing.SupportsFloat | typing.SupportsIndex = 0.0, variant: str = 'toolbox') -> NpsAuv:
    """
    The NPS AUV II in a current constant in NED: npsauv.m's forces at nu - nu_c (docs/estimation.md); a zero current is npsauv.m exactly.
    """
def paper_scenario() -> Scenario:
    """
    The paper's manoeuvre (the C++ definition).
    """
def physical_memory() -> int:
    """
    The machine's physical memory in bytes (0 if unknown).
    """
def pid_law_config(scenario: Scenario, gains: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}) -> PidAutopilotConfig:
    """
    The PidAutopilotConfig that run_with_controller(scenario, 'pid', gains) builds (for comparisons).
    """
def plant_descriptor(model: str, variant: str = '', parameters: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}) -> dict:
    """
    The descriptor of a registered plant model as a dict: states (name, unit, scale, angle), inputs (name, unit, lower, upper, rate_limit, penalty), reference_ranges, safe_envelope and roles (state and input names or None), with the model's description, variants and parameters. ValueError for an unknown model, variant or parameter.
    """
def plant_models() -> list[str]:
    """
    The names of the registered plant models.
    """
def plant_trim(model: str, x: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], variant: str = '', parameters: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}) -> list[float]:
    """
    The plant's trim inputs at the state x (the inputs a scenario without u0 starts from).
    """
def qss_methods() -> list[str]:
    """
    The registered QSS methods' names (qsscontrol.simulate's method).
    """
def register_controller_kind(name: str, make_law: collections.abc.Callable, description: str, gains: collections.abc.Sequence[dict] = [], needs_python: bool = True) -> None:
    """
    Registers (or replaces) a controller kind whose law is Python's: make_law(scenario, gains) returns
    (law, period) or (law, period, driven), the law as run_with_python_law takes it (step(t, x, u),
    optionally set_references, reset, set_speed_feedforward), flown by the C++ callback controller.
    `scenario`: the run's _core.Scenario (None without one); `gains`: the resolved [controller.<kind>]
    gains. `gains` rows: dicts {name, rule (any, nonnegative, positive, sign, switch, positive_or_inf),
    default (optional), doc}. A scenario may then choose kind = name.
    """
def register_plant_model(name: str, make: collections.abc.Callable, descriptor: dict, trim: collections.abc.Callable | None = None, variants: collections.abc.Sequence[str] = [], parameters: collections.abc.Sequence[dict] = [], description: str = '') -> None:
    """
    Registers a plant model built by the Python callable make(variant, parameters) -> Plant, with its descriptor as a dict (the keys plant_descriptor returns) and an optional trim(x) -> u. Use qsscontrol.register_plant_model, which also takes the typed descriptor.
    """
def resolve_controller_gains(kind: str, gains: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex], plant_model: str) -> dict[str, float]:
    """
    The defaults with `gains` over them, checked (ValueError naming controller.<kind>.<gain>).
    """
def run_filter(plant: Plant, config: FilterRunConfig) -> FilterRunResult:
    """
    A truth run (RK4 with process noise), the sensors and the EKF on it, all in C++.
    """
def run_scenario(scenario: Scenario, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    Runs a closed-loop scenario; memory_budget in bytes, 0 for the default.
    """
def run_with_controller(scenario: Scenario, kind: str, gains: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0, timed: bool = True) -> dict:
    """
    Runs a scenario dict under controller `kind` (odc, pid, smc) with gains over the defaults; the result dict also has update_times (s per control calculation), timed_updates, update_time_total. timed=False: no per-update timing (for odc: the scenario's own controller, which reallocations need).
    """
def run_with_python_law(scenario: Scenario, law: typing.Any, period: typing.SupportsFloat | typing.SupportsIndex, driven: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [], memory_budget: typing.SupportsInt | typing.SupportsIndex = 0, timed: bool = True, name: str = 'python', progress: typing.Any = None, chunks: typing.SupportsInt | typing.SupportsIndex = 100) -> dict:
    """
    Runs a closed-loop scenario (`_core.Scenario`) under a Python control law sampled every `period` s
    in the C++ QSS2 loop, with the rate limit and zero-order hold of the C++ PID and SMC. The law has
    step(t, x, u) -> u (required; the entries of `driven` are used) and optionally
    set_references(depth, heading, speed), reset(x), set_speed_feedforward(rpm). `driven`: input
    indices (empty: delta_r, delta_s and the thrust input). The result dict is run_with_controller's
    (update_times per sample, timed_updates, update_time_total) plus `driven`. With `progress`, the
    run advances in `chunks` pieces and calls progress(t, t_end) after each. An exception in the
    law, a command of the wrong shape or a non-finite command ends the run with ControlLawError naming
    the time (and the input).
    """
def scenario_limits() -> dict:
    """
    The bounds every scenario keeps, whatever its plant (scenario_validation.hpp).
    """
def sensor_kinds() -> list[str]:
    ...
def set_controller_kind_factory(name: str, make_law: collections.abc.Callable | None) -> None:
    """
    Supplies the factory of a registered kind (the core's "mpc", whose law is qsscontrol.mpc):
    make_law(scenario, gains) -> (law, period) or (law, period, driven), as register_controller_kind.
    None takes it away again (the kind is then refused at run time, as before).
    """
def simremus100_pid_gains() -> dict[str, float]:
    """
    SIMremus100.m's PID settings (PidAutopilotConfig.simremus100()) as pid gains.
    """
def simulate(plant: Plant, x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t_end: typing.SupportsFloat | typing.SupportsIndex, dq_rel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], dq_min: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], sample_times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], jacobian: str = 'plant', second_derivative: str = 'directional', log_events: bool = False, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0, method: str = 'qss2') -> dict:
    """
    Runs the QSS method `method` (qss_methods()) on plant from x0 to t_end; dq_rel and dq_min hold one value per state. memory_budget: bytes for the samples and the event log, 0 for the default. Returns a dict; qsscontrol.simulate wraps it in a SimulationResult.
    """
def ssa(angle: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The toolbox's smallest signed angle, in [-pi, pi).
    """
def validate_plant_config(plant: PlantConfig) -> tuple[int, int]:
    """
    A known model, one of its variants, only its parameters; ScenarioValueError naming plant.<key>. Returns the plant's numbers of states and inputs.
    """
def validate_scenario(scenario: Scenario, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
    """
    Every value rule of the scenario against its plant; ScenarioValueError (key_path, problem) or MemoryBudgetError for the first problem.
    """
__version__: str = '0.1.0'
