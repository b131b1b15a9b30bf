"""Published numbers of the thesis that the reports compare against (facts, ch. 4)."""

from __future__ import annotations

# Table 4.3: mean best speed (cm/s) and standard deviation after 1000 evaluations, 10 runs.
TABLE_4_3: dict[str, dict[str, tuple[float, float]]] = {
    "spider9": {"A": (3.35, 0.72), "B": (3.80, 0.41), "C": (3.62, 0.85), "D": (3.81, 0.69)},
    "spider13": {"A": (2.86, 0.59), "B": (3.50, 0.54), "C": (3.15, 0.84), "D": (3.99, 0.59)},
    "spider17": {"A": (1.38, 0.64), "B": (2.43, 0.65), "C": (2.61, 0.96), "D": (3.39, 0.70)},
    "gecko7": {"A": (3.61, 0.76), "B": (3.86, 0.74), "C": (4.44, 0.26), "D": (4.18, 0.61)},
    "gecko12": {"A": (3.68, 0.95), "B": (4.35, 1.04), "C": (3.76, 1.04), "D": (4.44, 0.87)},
    "gecko17": {"A": (1.64, 0.61), "B": (2.54, 0.33), "C": (2.20, 0.66), "D": (3.49, 1.33)},
    "snake5": {"A": (2.62, 1.23), "B": (3.20, 1.08), "C": (3.73, 0.95), "D": (4.17, 0.90)},
    "snake7": {"A": (4.65, 1.57), "B": (5.07, 1.20), "C": (5.03, 1.61), "D": (5.75, 0.97)},
    "snake9": {"A": (3.50, 1.90), "B": (4.75, 1.96), "C": (5.52, 1.88), "D": (6.00, 1.06)},
    "babyA": {"A": (3.51, 1.07), "B": (4.24, 0.49), "C": (4.01, 0.73), "D": (4.56, 0.40)},
    "babyB": {"A": (2.97, 1.14), "B": (3.75, 0.84), "C": (4.13, 0.67), "D": (3.77, 1.01)},
    "babyC": {"A": (2.29, 0.91), "B": (2.29, 0.72), "C": (2.34, 1.13), "D": (3.11, 0.57)},
}
# Table 4.1, last row: average improvement over A (%).
TABLE_4_1_AVERAGE = {"B": 25.41, "C": 27.41, "D": 49.75}
# Table 4.5, last row: average number of evaluations until the maximum speed was reached.
TABLE_4_5_AVERAGE = {"A": 312.06, "B": 443.74, "C": 578.04, "D": 584.73}
# Kruskal-Wallis over the four algorithms, and Table 4.6 (Dunn's test).
KRUSKAL_P = 3.51e-10
TABLE_4_6 = {
    ("A", "B"): 2.01e-3,
    ("A", "C"): 3.56e-4,
    ("A", "D"): 4.82e-11,
    ("B", "C"): 1.0,
    ("B", "D"): 2.53e-3,
    ("C", "D"): 1.15e-2,
}
