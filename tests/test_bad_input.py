"""Bad input gives an error that names the function and the problem, never an M2 internal.

Each snippet runs in its own M2 process after the package's preamble; the first error
line must contain the expected text (and, for DistortionVarieties, the function name).
"""

import pytest
from m2helpers import first_error_line, m2_errors

DV_PREAMBLE = "R = QQ[x,y,z]"
RM_PREAMBLE = "A = randomCameras(2, RandomSeed => 1); T = QQ[a_0..a_3, b_0..b_3]"

DV_BAD_INPUT = [
    ('distortionIdeal(ideal(x*y-z^2), {1,2})', "has 3 variables"),
    ('distortionIdeal(ideal(x*y-z^2), {1,-2,0})', "negative entry -2"),
    ('distortionIdeal(ideal(x*y-z^2), {1,1/2,0})', "is not an integer"),
    ('distortionIdeal(ideal(x*y-z^2), {0,0,0})', "nonzero distortion vector"),
    ('distortionIdeal(ideal(x*y-z^2), {})', "nonempty"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0}}, {}, {{1}}})', "u_1 is empty"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0}}, {{0,1}}, {{1}}})', "mixed length"),
    ('weightedInitialIdeal(ideal(x*y-z^2), {1,2})', "expected u a list of 3 nonnegative integers"),
    ('weightedInitialIdeal(ideal(x*y-z^2), {1,-2,0})', "expected u a list of 3 nonnegative integers"),
    ('distortionIdeal(ideal(x*y-z), {0,1,1})', "not homogeneous"),
    ('distortionIdeal(ideal(x*y-z^2), {0,1,1}, Strategy => "Magic")', "unknown Strategy"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}}, Strategy => "Iterated")',
     "not a succession of one-parameter distortions"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}}, Strategy => "Groebner")',
     "needs a one-parameter vector"),
    ('distortionDegree(ideal(x*y-z), {0,1,1})', "not homogeneous"),
    ('degreeBound(ideal(x*y-z^2), {1,2,3,4})', "has 3 variables"),
    ('twoViewModel "H"', "unknown model or descriptor"),
    ('distortionConfiguration "lambda+H+lambda"', "unknown model or descriptor"),
    ('distortionConfiguration "f+F+lambda"', "F is already uncalibrated"),
    ('distortionConfiguration "F"', "no distortion parameter"),
    ('distortionConfiguration "lambda+F+kappa"', "cannot read"),
    ('scrollIdeal {{{0,0}}, {{0,0},{1,0}}}', "use cayleyIdeal"),
    ('distort(x^2, 0, {1,2,3,4})', "has 3 variables"),
    ('distort(x^2+y^2, 5, {1,2,3})', "does not exist"),
    ('distort(x^2, 0, {1,2,3}, ScrollOrder => "Up")', "unknown ScrollOrder"),
    ('chowPoint ideal(x+y)', "not a monomial"),
    ('tropicalFan(twoViewModel "E", MaxAttempts => 0)', "expected MaxAttempts a positive integer"),
    ('minimalProblem "F+mu"', "unknown descriptor"),
    ('randomInstance(minimalProblem "F+lambda", CoefficientRing => QQ)', "expected CoefficientRing a finite prime field"),
    ('eliminationTemplate(minimalProblem "F+lambda", ActionVariable => 7)', "expected ActionVariable an integer from 1 to 3"),
]

RM_BAD_INPUT = [
    ("randomCameras 1", "expected n >= 2"),
    ("rigidMultiviewIdeal {A#0}", "at least n = 2 cameras"),
    ("rigidMultiviewIdeal {A#0, matrix{{1,2,3},{4,5,6},{7,8,9}}}", "expected a 3x4 matrix"),
    ("rigidMultiviewIdeal {A#0, matrix{{1,0,0,0},{1,0,0,0},{0,0,1,0}}}", "has rank 2"),
    ("rigidMultiviewIdeal {A#0, A#0}", "coincide"),
    ("f = focalPoints A; rigidMultiviewIdeal {A#0, A#1, transpose gens ker transpose(f#0 + f#1)}", "collinear"),
    ("rigidMultiviewIdeal {A#0, sub(A#1, ZZ/101)}", "different rings"),
    ('rigidMultiviewIdeal(A, Strategy => "Magic")', "unknown Strategy"),
    ("rigidMultiviewIdeal(A, Constraint => a_0 + b_0)", "not bihomogeneous"),
    ("rigidMultiviewIdeal(A, Constraint => (a_0*b_0) * (a_1*b_1))", "reducible"),
    ("rigidMultiviewIdeal(A, Constraint => a_0*b_0 + a_1)", "not bihomogeneous"),
    ("rigidMultiviewIdeal(A, Constraint => a_0 + a_1)", "both X and Y"),
    ("sixteenOctics A", "needs n >= 3"),
    ("epipole(A, 1, 1)", "two distinct camera indices"),
    ("multiviewSquare {A#0, A#0}", "multiviewSquare: the cameras are not in general position"),
    # each of these crashed M2, failed deep inside or named the wrong thing before (issue 21)
    ("randomCameras(3, Height => 0)", "expected Height a positive integer"),
    ("randomCameras(3, MaxAttempts => -5)", "expected MaxAttempts a positive integer"),
    ("randomCameras(3, CoefficientRing => RR)", "expected CoefficientRing QQ or ZZ/p"),
    ("randomCameras(3, RandomSeed => 1.5)", "expected RandomSeed an integer"),
    ("distanceConstraint 0", "expected a positive squared distance"),
    ("distanceConstraint(-1)", "expected a positive squared distance"),
    ("distanceConstraint(1, CoefficientRing => RR)", "expected CoefficientRing QQ or ZZ/p"),
    ("rigidMultiviewIdeal(A, CoefficientRing => RR)", "expected CoefficientRing QQ or ZZ/p"),
    ('rigidMultiviewIdeal(A, GroebnerStrategy => "Bogus")', "unknown GroebnerStrategy"),
    ("rigidMultiviewIdeal randomCameras(2, CoefficientRing => ZZ/2, RandomSeed => 1)", "perfect square"),
    ("rigidMultiviewIdeal(randomCameras(2, CoefficientRing => ZZ/3, RandomSeed => 1), Constraint => 3 * distanceConstraint 1)",
     "vanishes modulo 3"),
]

CASES = [("DistortionVarieties", c, m) for c, m in DV_BAD_INPUT] + [("RigidMultiview", c, m) for c, m in RM_BAD_INPUT]


@pytest.fixture(scope="module")
def outputs(m2_available):
    res = m2_errors("DistortionVarieties", DV_PREAMBLE, [c for c, _ in DV_BAD_INPUT])
    res.update(m2_errors("RigidMultiview", RM_PREAMBLE, [c for c, _ in RM_BAD_INPUT]))
    return res


@pytest.mark.parametrize("package,code,message", CASES)
def test_bad_input_gives_a_clear_error(outputs, package, code, message):
    rc, out = outputs[code]
    assert rc != 0
    first = first_error_line(out)
    assert message in first, first
    if package == "DistortionVarieties":
        assert code.split("(")[0].split(" ")[0] in first, first
