"""The paper's simulation study on the generated NumPy modules: integrators, motion
primitives, reference trajectories, open-loop commands and metrics, vectorised over batches."""
