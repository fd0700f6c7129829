-- -*- coding: utf-8 -*-
-- DistortionVarieties: the objects of Kileel, Kukelova, Pajdla, Sturmfels,
-- "Distortion Varieties" (Found. Comput. Math. 2018), computed from first principles.

-- the symbols shared with the sibling package (RandomSeed, Symmetry): from next to this file,
-- a checkout or an installation prefix, else from the path
needsPackage("AlgebraicVision", FileName => (
    f := currentFileDirectory | "AlgebraicVision.m2"; if fileExists f then f else null))

newPackage(
    "DistortionVarieties",
    Version => "0.1.0",
    Date => "December 12, 2026",
    Authors => {{Name => "Algebraic Vision project"}},
    Headline => "rational normal scrolls, Cayley varieties and distortion varieties",
    Keywords => {"Algebraic Geometry", "Toric Geometry"},
    PackageImports => {"Elimination", "FourTiTwo", "Polyhedra"},
    PackageExports => {"AlgebraicVision"},
    AuxiliaryFiles => true,
    DebuggingMode => false
    )

export {
    -- rings, scrolls, Cayley varieties
    "distortionRing", "scrollIdeal", "cayleyIdeal", "cayleyMatrix",
    -- Lemma 3.7, Theorem 3.10
    "distort", "ScrollOrder",
    "distortionIdeal", "weightedInitialIdeal",
    -- degrees: Prop 3.1, Thm 3.2, Cor 3.3, Ex 3.4
    "distortionDegree", "degreeBound", "chowPoint", "attainsDegreeBound", "sectionDegree",
    -- multi-parameter: Prop 4.2
    "isIteratedConfiguration", "iteratedSteps",
    -- two-view models and their distortion configurations
    "twoViewModel", "distortionConfiguration", "twoViewModelNames", "twoViewDescriptors", "twoViewParametrization",
    -- tropical varieties (Section 4.2, Table 4, Theorem 4.4)
    "tropicalFan", "tropicalSummary", "TropicalFan", "tropicalDistortionCheck", "tropicalDegree", "coordinateSymmetries", "Parametrization", "Candidates",
    -- Section 5: the f+E+lambda minimal problem, off-line
    "fELambdaMatrix", "fELambdaGenerators", "fELambdaTemplate", "ActionVariable", "Multipliers", "Formulation", "Eliminate", "Chart", "BasisSelection", "Trials",
    "MinimalProblem", "minimalProblem", "randomInstance", "EliminationTemplate", "eliminationTemplate",
    "UnivariateElimination", "univariateElimination"
    }

load "./DistortionVarieties/configurations.m2"
load "./DistortionVarieties/rings.m2"
load "./DistortionVarieties/distort.m2"
load "./DistortionVarieties/ideals.m2"
load "./DistortionVarieties/degrees.m2"
load "./DistortionVarieties/models.m2"
load "./DistortionVarieties/tropical.m2"
load "./DistortionVarieties/solver.m2"
load "./DistortionVarieties/problems.m2"

beginDocumentation()
load "./DistortionVarieties/docs.m2"
load "./DistortionVarieties/tests.m2"
