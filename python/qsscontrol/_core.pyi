"""
qsscontrol C++ core: executor, QSS2, plants, controller
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Ekf', 'EkfConfig', 'EventKind', 'FilterRunConfig', 'FilterRunResult', 'GaussMarkovConfig', 'Innovation', 'LinearPlant', 'LotkaVolterra', 'Measurement', 'MemoryBudgetError', 'ModelDomainError', 'NpsAuv', 'OceanCurrent', 'OceanCurrentConfig', 'Plant', 'PythonPlant', 'Remus100', 'ScenarioRun', 'SensorConfig', 'SensorSuite', 'SensorSuiteConfig', 'SimulationError', 'VanDerPol', 'adaptive_horizons', 'default_memory_budget', 'default_sensor', 'gamma', 'gamma_exact', 'npsauv_in_current', 'paper_scenario', 'physical_memory', 'plant_descriptor', 'plant_models', 'plant_trim', 'run_filter', 'run_scenario', 'scenario_record', 'sensor_kinds', 'simulate']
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
class ScenarioRun:
    """
    A closed-loop run advanced in pieces (for progress reports). One thread at a time: a call while another thread advances it raises RuntimeError.
    """
    def __init__(self, scenario: dict, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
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
def adaptive_horizons(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], term_states: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]], actuator_sets: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]], length: typing.SupportsFloat | typing.SupportsIndex, max_length: typing.SupportsFloat | typing.SupportsIndex) -> list[float]:
    """
    The adaptive policy's tau per objective for the linear model (A, B).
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
def npsauv_in_current(current_speed: typing.SupportsFloat | typing.SupportsIndex, current_direction: typing.SupportsFloat | typing.SupportsIndex = 0.0, current_vertical: typing.SupportsFloat | typing.SupportsIndex = 0.0, variant: str = 'toolbox') -> NpsAuv:
    """
    The NPS AUV II in a current constant in NED: npsauv.m's forces at nu - nu_c (docs/estimation.md); a zero current is npsauv.m exactly.
    """
def paper_scenario() -> dict:
    """
    The paper's manoeuvre as a dict of plain values (the C++ definition).
    """
def physical_memory() -> int:
    """
    The machine's physical memory in bytes (0 if unknown).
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
def run_filter(plant: Plant, config: FilterRunConfig) -> FilterRunResult:
    """
    A truth run (RK4 with process noise), the sensors and the EKF on it, all in C++.
    """
def run_scenario(scenario: dict, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    Runs a closed-loop scenario given as a dict; memory_budget in bytes, 0 for the default.
    """
def scenario_record(t_end: typing.SupportsFloat | typing.SupportsIndex, sample_period: typing.SupportsFloat | typing.SupportsIndex, n_objectives: typing.SupportsInt | typing.SupportsIndex, n_terms: typing.SupportsInt | typing.SupportsIndex, n_states: typing.SupportsInt | typing.SupportsIndex = 12, n_inputs: typing.SupportsInt | typing.SupportsIndex = 6) -> tuple[int, int]:
    """
    (samples, bytes per sample) of a scenario's result, as the memory budget counts them (the plant's sizes default to the NPS AUV's).
    """
def sensor_kinds() -> list[str]:
    ...
def simulate(plant: Plant, x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t_end: typing.SupportsFloat | typing.SupportsIndex, dq_rel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], dq_min: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], sample_times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], jacobian: str = 'plant', second_derivative: str = 'directional', log_events: bool = False, memory_budget: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    Runs QSS2 on plant from x0 to t_end; dq_rel and dq_min hold one value per state. memory_budget: bytes for the samples and the event log, 0 for the default. Returns a dict; qsscontrol.simulate wraps it in a SimulationResult.
    """
__version__: str = '0.1.0'
