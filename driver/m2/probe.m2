-- probe.m2: a job kind for testing the driver's failure handling (never used in sweeps).
--
--   M2 --script driver/m2/probe.m2 SPEC.json OUT.json
--
-- SPEC: {"jobs": [{"behaviour": B, "value": k, "seed": s}, ...]} with B one of
--   "ok" (result {"value": k, "square": k^2, "seed": s}), "error" (an M2 error),
--   "crash" (exit 3 without output), "sleep" (sleep k seconds, then ok), "no-json" (exit 0
--   without writing), "invalid-json" (write text that is not JSON), "memory" (allocate
--   until the memory limit stops the process), "echo" (result: the string field "text",
--   which is data and never evaluated), "orphan" (start a background `sleep 600` that keeps
--   M2's output open, then exit 3: a gfan left behind), "hang" (wait for a foreground
--   `sleep 600`: M2 waiting for gfan).  ("die" and "kill-parent" are handled on the Python
--   side, in the job process; if they reach M2 they behave as "ok".)
needsPackage "JSON";
spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
results = apply(spec#"jobs", j -> (
    b := j#"behaviour";
    k := if j#?"value" then j#"value" else 0;
    if b == "error" then error("probe: failing on purpose (value " | toString k | ")");
    if b == "crash" then exit 3;
    if b == "orphan" then (run "sleep 600 &"; exit 3);
    if b == "hang" then run "sleep 600";
    if b == "no-json" then exit 0;
    if b == "invalid-json" then (outFile << "{not json" << close; exit 0);
    if b == "memory" then (L := {}; while true do L = append(L, toList(10^6 : k)));
    if b == "sleep" then sleep k;
    if b == "echo" then new HashTable from {"text" => j#"text"}
    else new HashTable from {"value" => k, "square" => k^2, "seed" => (if j#?"seed" then j#"seed" else 0)}));
outFile << toJSON(new HashTable from {"m2_version" => version#"VERSION", "results" => results}) << endl << close;
