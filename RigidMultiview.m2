-- -*- coding: utf-8 -*-
-- RigidMultiview: the objects of Joswig, Kileel, Sturmfels, Wagner, "Rigid Multiview
-- Varieties" (Int. J. Algebra Comput. 2016), computed from first principles.

-- the symbols shared with the sibling package (RandomSeed, Symmetry): from next to this file,
-- a checkout or an installation prefix, else from the path
needsPackage("AlgebraicVision", FileName => (
    f := currentFileDirectory | "AlgebraicVision.m2"; if fileExists f then f else null))

newPackage(
    "RigidMultiview",
    Version => "0.1.0",
    Date => "December 12, 2026",
    Authors => {{Name => "Algebraic Vision project"}},
    Headline => "multiview and rigid multiview varieties of n cameras",
    Keywords => {"Algebraic Geometry", "Commutative Algebra"},
    PackageExports => {"AlgebraicVision"},
    AuxiliaryFiles => true,
    DebuggingMode => false
    )

export {
    -- cameras
    "randomCameras", "focalPoints", "isGeneralPosition", "epipole",
    -- rings, multiview ideal, triangulation
    "multiviewRing", "rigidRing", "pointMatrices", "multiviewIdeal", "multiviewSquare", "triangulationMatrix", "cramerPoint",
    -- rigid multiview ideal
    "rigidMultiviewIdeal", "distanceConstraint", "Constraint", "GroebnerStrategy", "ImageCoordinates",
    -- generators and counts
    "octicGenerators", "sixteenOctics", "tensorOctics", "Rows", "conjecturedGeneratorCount",
    "multidegreeClasses", "MultidegreeClasses", "RadicalCertificate", "RigidCertificate", "radicalCertificate", "Generators", "MaxPower", "triangulationCover", "CramerPoints",
    "groebnerFanDegrees",
    -- Section 4
    "pointsRing", "multiPointIdeal", "coplanarDeterminants", "triangleConstraints", "unlabeledImage", "imageDimension",
    -- interpolation, one multidegree at a time
    "rigidGeneratorCount", "fullSupportOrbits", "Margin"
    }

load "./RigidMultiview/cameras.m2"
load "./RigidMultiview/multiview.m2"
load "./RigidMultiview/rigid.m2"
load "./RigidMultiview/triples.m2"
load "./RigidMultiview/generators.m2"
load "./RigidMultiview/constraints.m2"
load "./RigidMultiview/fan.m2"
load "./RigidMultiview/interpolation.m2"

beginDocumentation()
load "./RigidMultiview/docs.m2"
load "./RigidMultiview/tests.m2"
