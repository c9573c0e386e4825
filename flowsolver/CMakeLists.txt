# flowsolver: see the flowsolver issues.
