-- jobs.m2: the driver's job protocol, loaded by every job script (rm_jobs.m2, dv_jobs.m2, probe.m2).
--
--   M2 --script driver/m2/<script> SPEC.json OUT.json
--
-- SPEC is {"jobs": [spec, ...]}: the driver's job specs exactly as the store keeps them (all of
-- kinds the script serves), read with M2's JSON package (data only, never evaluated).  OUT is
-- {"m2_version": ..., "results": [result, ...]}, one result per spec, in order; a failing job
-- is an M2 error (the driver then reruns the batch's jobs one by one).  The result of each kind
-- has a schema (driver/schemas.py), checked by the tests.

needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";

-- timings in integer milliseconds: M2 1.21's JSON writes RR without a leading zero (".5"),
-- which is not valid JSON
ms = t -> round(1000 * t)

-- a field of a spec, or its default
field = (spec, key, default) -> if spec#?key then spec#key else default
-- an entry of the spec's "options" object, or its default
option = (spec, key, default) -> if spec#?"options" and spec#"options"#?key then spec#"options"#key else default

-- run every job of the spec file through entries#kind (a function of the spec) and write OUT
runJobs = entries -> (
    jobs := (fromJSON get scriptCommandLine#1)#"jobs";
    results := apply(jobs, spec -> (
        k := spec#"kind";
        if not entries#?k then error("jobs.m2: this script runs the kinds " | demark(", ", sort keys entries)
            | ", not " | toString k);
        entries#k spec));
    scriptCommandLine#2 << toJSON(new HashTable from {"m2_version" => version#"VERSION", "results" => results},
        Indent => 1) << endl << close)
