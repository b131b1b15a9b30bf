"""Published numbers of thesis ch. 8-10 that the `lamarck` report sets next to ours."""

from __future__ import annotations

# Table 8.1: Dunn's test p values between learner-controller combinations (last evaluation).
TABLE_8_1: dict[tuple[str, str], float] = {
    ("mpo-spl", "mpo-cpg"): 0.0890,
    ("mpo-spl", "cppn-spl"): 0.0001,
    ("mpo-cpg", "cppn-spl"): 0.0065,
    ("mpo-spl", "cppn-cpg"): 0.0102,
    ("mpo-cpg", "cppn-cpg"): 0.1654,
    ("cppn-spl", "cppn-cpg"): 0.0655,
}
KRUSKAL_8_1 = (15.63, "0 (as printed)")  # H and p at the last evaluation (§8.3.1)

# Table 8.2: Dunn's test p values against the baseline ("initial"), at evaluations 250 / 1000.
TABLE_8_2: dict[str, dict[str, float]] = {
    "early": {"5+5": 0.017, "3+3+4": 0.013, "non-parent": 1.00},
    "end": {"5+5": 1.00, "3+3+4": 1.00, "non-parent": 1.00},
}
KRUSKAL_8_2 = {"early": (13.57, "0 (as printed)"), "end": (1.53, "0.67")}
# Figure 8.5b: linear fit of improvement against retained parental material.
FIGURE_8_5_FIT = {"r2": 0.363, "p": 0.086}

# Table 9.1: Wilcoxon p values, initial vs final generation and Lamarckian vs Darwinian final.
TABLE_9_1: dict[str, tuple[float, float, float]] = {
    "branching": (6e-3, 0.67, 0.43),
    "limbs": (8e-6, 1e-3, 0.02),
    "length_of_limbs": (2e-3, 2e-3, 0.96),
    "coverage": (9e-8, 0.1, 1e-5),
    "joints": (0.17, 4e-3, 0.11),
    "proportion": (5e-3, 0.4, 4e-5),
    "symmetry": (6e-3, 0.67, 7e-3),
    "size": (2e-8, 0.2, 5e-6),
}
# Table 9.2: Mann-Kendall coefficient and p value over generations (Lamarckian, Darwinian).
TABLE_9_2: dict[str, tuple[float, float, float, float]] = {
    "branching": (0.07, 8e-3, 0.01, 0.72),
    "limbs": (-0.12, 2.6e-7, -0.1, 4.6e-4),
    "length_of_limbs": (0.07, 8.7e-3, 0.1, 3.2e-5),
    "coverage": (-0.17, 2.5e-14, -0.03, 0.17),
    "joints": (-0.05, 2.8e-2, -0.06, 0.02),
    "proportion": (0.05, 1.3e-2, -0.03, 0.09),
    "symmetry": (0.05, 2.4e-2, -0.04, 0.07),
    "size": (0.16, 2.2e-16, 0.006, 0.76),
}
# Table 10.1: Spearman's correlation of the Lamarckian improvement with the parent-offspring
# tree edit distance and descriptor differences.
TABLE_10_1: dict[str, tuple[float, float]] = {
    "tree_edit_distance": (-0.2, 1.6e-11),
    "length_of_limbs": (-0.27, 1.9e-4),
    "coverage": (-0.29, 8.56e-5),
    "joints": (-0.3, 4.38e-5),
    "proportion": (-0.2, 5.2e-3),
    "size": (-0.23, 1.7e-3),
}
# The descriptors of Figure 10.11 / Table 10.1, and the three of Figures 9.6 and 10.12.
FIGURE_10_11_DESCRIPTORS = ("length_of_limbs", "coverage", "joints", "proportion", "size")
DENSITY_DESCRIPTORS = ("size", "proportion", "coverage")
