-- cameras.m2: the random cameras of RigidMultiview's randomCameras, for numpy jobs that must
-- see the same cameras as the M2 jobs (the interpolation of driver/interp.py).
--
--   M2 --script driver/m2/cameras.m2 SPEC.json OUT.json
--
-- SPEC: {"n": n, "seed": s, "field": p}; OUT: {"cameras": [[[a_ij] 3 rows] per camera],
-- entries as integers in [0, p), "m2_version": ...}.
needsPackage "JSON";
spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
needsPackage("RigidMultiview", FileName => realpath(currentFileDirectory | "../..") | "/RigidMultiview.m2");
kk = ZZ/(spec#"field");
A = randomCameras(spec#"n", RandomSeed => spec#"seed", CoefficientRing => kk);
lifted = apply(A, a -> apply(entries a, r -> apply(r, x -> (y := lift(x, ZZ); if y < 0 then y + char kk else y))));
outFile << toJSON(new HashTable from {"m2_version" => version#"VERSION", "cameras" => lifted}) << endl << close;
