-- rm_bench.m2: rigidMultiviewIdeal by the default two-stage elimination in the sparse normal
-- form, against the one-stage elimination in that form ("Sparse"), the pairs of camera triples
-- ("Triples") and plain elimination (the paper's Listing 1), same cameras, same run.
--   M2 --script driver/m2/rm_bench.m2 SPEC.json OUT.json
--   SPEC: {"cases": [[n, p, baseline], ...], "one_stage": true}   p = 0 for QQ; baseline false skips
--   plain elimination, "one_stage": false the one-stage elimination, "triples": false Strategy
--   "Triples" (pairs of camera triples, certified; n >= 3)
-- CPU milliseconds as integers (M2 1.21's JSON writes RR without a leading zero).

needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";
needsPackage("RigidMultiview", FileName => repoRoot | "RigidMultiview.m2");

spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
ms = f -> (t := cpuTime(); r := f(); (r, round(1000 * (cpuTime() - t))))

rows = apply(spec#"cases", c -> (
    (n, p, baseline) := toSequence c;
    kk := if p == 0 then QQ else ZZ/p;
    stderr << "rm_bench: n = " << n << " over " << toString kk << endl;
    A := randomCameras(n, RandomSeed => 1, CoefficientRing => kk);
    (Jn, tn) := ms(() -> rigidMultiviewIdeal(A, ImageCoordinates => "Normalized"));
    row := new MutableHashTable from {"n" => n, "field" => toString kk, "gens" => numgens Jn, "ms_sparse" => tn};
    -- the default call (ImageCoordinates => "Original") after the normalized one: the elimination
    -- is cached, so this is the change of coordinates back alone (unless "map_back": false)
    if not (spec#?"map_back" and not spec#"map_back") then (
        (J, t) := ms(() -> rigidMultiviewIdeal(A));
        row#"ms_map_back" = t);
    -- the one-stage elimination in the same normal form (Strategy "Sparse"), unless the spec
    -- says "one_stage": false
    if not (spec#?"one_stage" and not spec#"one_stage") then (
        (J1, t1) := ms(() -> rigidMultiviewIdeal(A, ImageCoordinates => "Normalized", Strategy => "Sparse"));
        row#"ms_one_stage" = t1;
        row#"one_stage_equal" = (J1 == Jn));
    -- Strategy "Triples" (pairs of camera triples with the certificate) for n >= 3, unless the
    -- spec says "triples": false; its result must equal the two-stage one
    if n >= 3 and not (spec#?"triples" and not spec#"triples") then (
        (Jt, tt) := ms(() -> rigidMultiviewIdeal(A, ImageCoordinates => "Normalized", Strategy => "Triples"));
        row#"ms_triples" = tt;
        row#"triples_equal" = (Jt == Jn));
    if baseline then (
        (Je, te) := ms(() -> rigidMultiviewIdeal(A, Strategy => "Eliminate"));
        row#"ms_eliminate" = te;
        row#"gens_eliminate" = numgens Je);
    new HashTable from row));

outFile << toJSON(new HashTable from {"m2_version" => version#"VERSION", "rows" => rows}, Indent => 1) << endl << close;
