-- dv_bench.m2: time the package's strategies against plain elimination, in one run.
--   M2 --script driver/m2/dv_bench.m2 SPEC.json OUT.json     SPEC: {"repeats": 3}
-- For each row of Tables 1-3: distortionDegree (Theorem 3.2, iterated through Prop 4.2),
-- distortionIdeal by its default strategy (Theorem 3.10 / Prop 4.2), and the baseline:
-- elimination of the graph of the parametrization, then degree.  Minimum over repeats, in
-- microseconds (integers: M2 1.21's JSON writes RR without a leading zero).

needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";
needsPackage("DistortionVarieties", FileName => repoRoot | "DistortionVarieties.m2");

spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
repeats = if spec#?"repeats" then spec#"repeats" else 3;
descs = if spec#?"descriptors" then spec#"descriptors" else twoViewDescriptors;

-- a fresh copy of the ideal each time, so nothing cached in I.cache is reused
best = f -> min apply(repeats, k -> (t := cpuTime(); f(); round(1000000 * (cpuTime() - t))))

rows = apply(descs, desc -> (
    stderr << "dv_bench: " << desc << endl;
    X := twoViewModel desc; u := distortionConfiguration desc;
    fresh := () -> ideal gens X;
    new HashTable from {
        "descriptor" => desc,
        "us_degree_theorem32" => best(() -> distortionDegree(fresh(), u)),
        "us_ideal_fast" => best(() -> distortionIdeal(fresh(), u)),
        "us_ideal_eliminate" => best(() -> distortionIdeal(fresh(), u, Strategy => "Eliminate")),
        "us_degree_eliminate" => best(() -> degree distortionIdeal(fresh(), u, Strategy => "Eliminate",
                MinimalGenerators => false))}));

outFile << toJSON(new HashTable from {"m2_version" => version#"VERSION", "repeats" => repeats, "rows" => rows},
    Indent => 1) << endl << close;
