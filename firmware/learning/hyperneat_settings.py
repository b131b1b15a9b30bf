"""HyperNEAT's parameters (Table 10.2 and the choices in firmware/learning/README.md) and the
neat-python genome config they make."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import neat

from firmware.brains.cppn import ACTIVATION_NAMES, CPG_INPUTS, CPG_OUTPUTS
from firmware.brains.json_fields import as_float, as_int, as_list, require_object


@dataclass(frozen=True)
class HyperNEATSettings:
    """HyperNEAT parameters (defaults: Table 10.2, plus our choices in the module docstring)."""

    population_size: int = 10
    elitism: float = 0.1
    p_weight: float = 0.8
    sigma_weight: float = 0.8
    p_param: float = 0.8
    sigma_param: float = 0.8
    p_augment: float = 0.8
    p_activation: float = 0.1
    weight_limit: float = 3.0
    bias_limit: float = 3.0
    compatibility_threshold: float = 1.5
    disjoint_coefficient: float = 1.0
    weight_coefficient: float = 0.5
    activations: tuple[str, ...] = ACTIVATION_NAMES
    n_inputs: int = CPG_INPUTS
    n_outputs: int = CPG_OUTPUTS

    def __post_init__(self) -> None:
        w = "hyperneat settings"
        as_int(self.population_size, f"{w}.population_size", low=2)
        as_float(self.elitism, f"{w}.elitism", 0.0, 1.0)
        if self.elite_count >= self.population_size:
            raise ValueError(f"{w}.elitism: leaves no room for offspring")
        for name in ("p_weight", "p_param", "p_augment", "p_activation"):
            as_float(getattr(self, name), f"{w}.{name}", 0.0, 1.0)
        for name in ("sigma_weight", "sigma_param", "disjoint_coefficient", "weight_coefficient"):
            as_float(getattr(self, name), f"{w}.{name}", 0.0)
        for name in ("weight_limit", "bias_limit", "compatibility_threshold"):
            as_float(getattr(self, name), f"{w}.{name}", 0.0, low_open=True)
        if not self.activations or any(a not in ACTIVATION_NAMES for a in self.activations):
            raise ValueError(f"{w}.activations: choose from {', '.join(ACTIVATION_NAMES)}")
        as_int(self.n_inputs, f"{w}.n_inputs", low=1)
        as_int(self.n_outputs, f"{w}.n_outputs", low=1)

    @property
    def elite_count(self) -> int:
        """CPPNs carried over unchanged each generation."""
        return round(self.elitism * self.population_size)

    @property
    def offspring_count(self) -> int:
        """New CPPNs bred each generation (Table 10.2: 9)."""
        return self.population_size - self.elite_count

    def to_json(self) -> dict[str, Any]:
        """As a JSON object."""
        data = asdict(self)
        data["activations"] = list(self.activations)
        return data

    @classmethod
    def from_json(cls, data: Any, where: str = "settings") -> HyperNEATSettings:
        """Parse `to_json` output (missing keys take defaults); ValueError naming the field."""
        obj = require_object(data, where)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(obj) - known)
        if unknown:
            raise ValueError(f"{where}: unknown settings {', '.join(unknown)}")
        values = dict(obj)
        if "activations" in values:
            values["activations"] = tuple(as_list(values["activations"], f"{where}.activations"))
        try:
            return cls(**values)
        except TypeError as error:
            raise ValueError(f"{where}: {error}") from None

    def neat_config(self) -> Any:
        """A neat-python DefaultGenomeConfig with every key given."""
        half = self.p_augment / 2
        params = {
            "num_inputs": self.n_inputs,
            "num_outputs": self.n_outputs,
            "num_hidden": 0,
            "feed_forward": "true",
            "initial_connection": "full_direct",
            "compatibility_disjoint_coefficient": self.disjoint_coefficient,
            "compatibility_weight_coefficient": self.weight_coefficient,
            "conn_add_prob": half,
            "conn_delete_prob": 0.0,
            "node_add_prob": half,
            "node_delete_prob": 0.0,
            "single_structural_mutation": "true",
            "structural_mutation_surer": "default",
            "bias_init_mean": 0.0,
            "bias_init_stdev": 1.0,
            "bias_init_type": "gaussian",
            "bias_replace_rate": 0.0,
            "bias_mutate_rate": self.p_param,
            "bias_mutate_power": self.sigma_param,
            "bias_max_value": self.bias_limit,
            "bias_min_value": -self.bias_limit,
            "response_init_mean": 1.0,
            "response_init_stdev": 0.0,
            "response_init_type": "gaussian",
            "response_replace_rate": 0.0,
            "response_mutate_rate": 0.0,
            "response_mutate_power": 0.0,
            "response_max_value": 1.0,
            "response_min_value": 1.0,
            "activation_default": "random",
            "activation_options": " ".join(self.activations),
            "activation_mutate_rate": self.p_activation,
            "aggregation_default": "sum",
            "aggregation_options": "sum",
            "aggregation_mutate_rate": 0.0,
            "time_constant_init_mean": 1.0,
            "time_constant_init_stdev": 0.0,
            "time_constant_init_type": "gaussian",
            "time_constant_replace_rate": 0.0,
            "time_constant_mutate_rate": 0.0,
            "time_constant_mutate_power": 0.0,
            "time_constant_max_value": 1.0,
            "time_constant_min_value": 1.0,
            "weight_init_mean": 0.0,
            "weight_init_stdev": 1.0,
            "weight_init_type": "gaussian",
            "weight_replace_rate": 0.0,
            "weight_mutate_rate": self.p_weight,
            "weight_mutate_power": self.sigma_weight,
            "weight_max_value": self.weight_limit,
            "weight_min_value": -self.weight_limit,
            "enabled_default": "true",
            "enabled_mutate_rate": 0.0,
            "enabled_rate_to_true_add": 0.0,
            "enabled_rate_to_false_add": 0.0,
        }
        return neat.DefaultGenome.parse_config({k: str(v) for k, v in params.items()})
