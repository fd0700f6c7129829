-- -*- coding: utf-8 -*-
-- AlgebraicVision: the symbols that DistortionVarieties and RigidMultiview share, so that both
-- packages load together in one session and an option means the same symbol in both.

newPackage(
    "AlgebraicVision",
    Version => "0.1.0",
    Date => "December 18, 2026",
    Authors => {{Name => "Algebraic Vision project"}},
    Headline => "shared symbols of DistortionVarieties and RigidMultiview",
    Keywords => {"Algebraic Geometry"},
    -- Symmetry is Tropical's own option name: exporting Tropical makes it one symbol everywhere
    PackageExports => {"Tropical"},
    DebuggingMode => false
    )

export {"RandomSeed", "MaxAttempts"}

beginDocumentation()

doc ///
  Key
    AlgebraicVision
  Headline
    shared symbols of DistortionVarieties and RigidMultiview
  Description
    Text
      The packages @TT "DistortionVarieties"@ (Kileel, Kukelova, Pajdla, Sturmfels,
      {\em Distortion varieties}) and @TT "RigidMultiview"@ (Joswig, Kileel, Sturmfels, Wagner,
      {\em Rigid multiview varieties}) both load this package, so that the option names they share
      are one symbol each and both packages can be used in one session:
    Code
      UL {
          LI {TT "RandomSeed", ": the seed of every randomized function of both packages"},
          LI {TT "MaxAttempts", ": how often a randomized function draws again before it gives up"},
          LI {TT "Symmetry", ": coordinate permutations fixing an ideal, the option name of ",
              TT "Tropical", " (this package exports ", TT "Tropical", ")"}
          }
    Text
      Loading either package loads this one; it has no functions of its own.
    Example
      RandomSeed
      package Symmetry
  Subnodes
    RandomSeed
    MaxAttempts
///

doc ///
  Key
    MaxAttempts
  Headline
    the name of the option bounding the random draws of DistortionVarieties and RigidMultiview
  Description
    Text
      A function with this option draws random data (cameras, weight vectors, slices) again
      when a draw is degenerate, at most the given number of times, and then stops with an
      error that says so.  ({\tt Tries}, the name ReesAlgebra and NumericalImplicitization use,
      would clash with them in a session that loads either.)  Used by @TT "randomCameras"@ and
      @TT "imageDimension"@ (RigidMultiview) and @TT "tropicalFan"@ and @TT "tropicalSummary"@
      (DistortionVarieties).
    Example
      MaxAttempts
///

doc ///
  Key
    RandomSeed
  Headline
    the name of the seed option of DistortionVarieties and RigidMultiview
  Description
    Text
      A function with this option calls @TO setRandomSeed@ with the given integer before it draws
      its random data, so that its result is reproducible; the default is the function's own.
    Example
      RandomSeed
  SeeAlso
    setRandomSeed
///

TEST ///
assert(toString package RandomSeed == "AlgebraicVision");
assert(toString package MaxAttempts == "AlgebraicVision");
assert(toString package Symmetry == "Tropical");
///

-- both packages in one session (from the checkout this package was loaded from), every shared
-- option through each of them, and Tropical loaded after them
TEST ///
dir = AlgebraicVision#"source directory";
needsPackage("DistortionVarieties", FileName => dir | "DistortionVarieties.m2");
needsPackage("RigidMultiview", FileName => dir | "RigidMultiview.m2");
needsPackage "Tropical";
I = twoViewModel "F";
s = tropicalSummary(I, Parametrization => twoViewParametrization "F", Symmetry => {}, RandomSeed => 2);
assert(s#"fVector" == {9, 18, 15});
assert(tropicalSummary(I, Parametrization => twoViewParametrization "F", Symmetry => coordinateSymmetries I) === s);
assert(sectionDegree(twoViewModel "E", RandomSeed => 1) == 10);
assert(randomCameras(2, RandomSeed => 3) == randomCameras(2, RandomSeed => 3));
assert(randomCameras(2, RandomSeed => 3) != randomCameras(2, RandomSeed => 4));
assert(#randomCameras(2, MaxAttempts => 1, RandomSeed => 3) == 2);
assert(try (tropicalFan(twoViewModel "E", Parametrization => twoViewParametrization "E", MaxAttempts => 0); false) else true);
needsPackage "ReesAlgebra";   -- its Tries no longer clashes with ours
S = ZZ/32003[x_1,x_2,y_1,y_2, Degrees => {{1,0},{1,0},{0,1},{0,1}}];
K = ideal(x_1*y_1 + x_2*y_2, x_1^2*y_2 - x_2^2*y_1);
assert((groebnerFanDegrees(K, Symmetry => {{1,0,3,2}}))#"bases" == 5);
///
