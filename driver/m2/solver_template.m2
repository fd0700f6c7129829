-- solver_template.m2: export the f+E+lambda elimination template (Section 5) as JSON.
--
--   M2 --script driver/m2/solver_template.m2 SPEC.json OUT.json
--
-- SPEC: {"seed": 1, "prime": 30011, "action": 4}.  The template's structure (which monomial
-- multiplies which generator, the column order E | R | B, the standard monomials B, the action
-- variable) is computed by fELambdaTemplate for random data over ZZ/prime; the generators are
-- exported over QQ (integer coefficients) as lists of [coefficient, exponents of m].
needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";
needsPackage("DistortionVarieties", FileName => repoRoot | "DistortionVarieties.m2");

spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
seed = if spec#?"seed" then spec#"seed" else 1;
p = if spec#?"prime" then spec#"prime" else 30011;
a = if spec#?"action" then spec#"action" else 4;
t0 = cpuTime();
T = fELambdaTemplate(RandomSeed => seed, CoefficientRing => ZZ/p, ActionVariable => a);
expo = m -> first exponents m;
G = T#"generators";  -- over QQ, in the template's order
terms' = f -> apply(terms f, t -> {(leadCoefficient t) // 1, expo leadMonomial t});
result = new HashTable from {
    "problem" => "f+E+lambda: G''_[v] of Distortion Varieties, Section 5",
    "m" => {"x11", "x12", "x13", "y13", "x21", "x22", "x23", "y23", "x31", "x32", "x33", "y33"},
    "generators" => apply(G, terms'),
    "degrees" => T#"degrees",
    "gamma" => {"g1", "g2", "g3", "g4"},
    "basis" => apply(T#"basis", expo),
    "action" => T#"action",
    "R" => apply(T#"R", expo),
    "E" => apply(T#"E", expo),
    "rows" => apply(T#"rows", r -> {r#0, expo r#1}),
    "shape" => toList T#"shape",
    "rank_E" => T#"rankE",
    "full_rows" => T#"fullRows",
    "monomials" => T#"monomials",
    "provenance" => new HashTable from {
        "command" => "M2 --script driver/m2/solver_template.m2 SPEC OUT (python3 -m driver template)",
        "m2_version" => version#"VERSION", "seed" => seed, "prime" => p,
        "date" => replace("\n", "", get "!date -u '+%Y-%m-%d %H:%M UTC'"),
        "ms" => round(1000 * (cpuTime() - t0))}};
outFile << toJSON(result, Indent => 1) << endl << close;
