"""Exceptions shared by every layer of foilsweep."""


class ConvergenceError(RuntimeError):
    """A time step whose quasi-Newton solve did not converge.

    Carries where it happened so a sweep can record it: ``t`` (time of the step that failed), ``step``
    (its index counted from the start of the run), ``residual`` (the scaled residual norm reached) and
    ``parameters`` (a dict of the physical parameters and numerics).
    """

    def __init__(self, message: str, *, t: float, step: int, residual: float, parameters: dict):
        super().__init__(message)
        self.t = t
        self.step = step
        self.residual = residual
        self.parameters = dict(parameters)
