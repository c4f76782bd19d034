"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

from cpgdraw.transfer.acquisition import GAConfig, termination


def test_paper_ga_preset_is_matlabs_gamultiobj():
    p = GAConfig.paper()
    assert (p.pop_size, p.crossover_fraction, p.pareto_fraction, p.max_generations) == (50, 0.8, 0.35, 400)
    assert not p.ik_seeded and not p.ik_bounds and not p.stop_at_goal and p.stall_generations == 100
    assert type(termination(p)).__name__ == "DefaultMultiObjectiveTermination"
