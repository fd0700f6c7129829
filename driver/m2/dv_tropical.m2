-- dv_tropical.m2: the tropical variety of a two-view model (Table 4) through gfan, from a
-- starting cone built from the model's parametrization, with or without its coordinate
-- symmetries (row and column permutations and the transposition that fix the ideal).
--
--   M2 --script driver/m2/dv_tropical.m2 SPEC.json OUT.json
--
-- SPEC (read with M2's JSON package, data only), by kind:
--   dv_tropical {"model": "E", "symmetry": true, "seed": 0}: OUT {"m2_version", "gfan_version",
--     "model", "dim", "lineality", "f_vector", "multiplicities" (multiplicity => number of
--     maximal cones), "symmetries", "seconds", "rays", "lineality_space", "maximal_cones",
--     "cone_multiplicities"} -- the fan itself, so the store keeps it;
--   dv_tropical_degree {"descriptor": "F+lambda", "seed": 0}: deg X_[u] by the method after
--     Theorem 4.4 (tropicalDegree, xi drawn from the seed): OUT {"deg_Xu_tropical", "seconds"};
--   dv_theorem44 {"seed": 0}: Theorem 4.4 on Example 2.1's conic, lines and point and Example
--     4.1's conic: trop(X_[u]) computed directly and as trop(X) + rowspace(u~), and the degree by
--     both routes.  OUT {"examples": {name: {"agree", "dim", "deg_groebner", "deg_tropical"}}}.

needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";
needsPackage("DistortionVarieties", FileName => repoRoot | "DistortionVarieties.m2");

spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
kind = spec#"kind";
sd = spec#"seed";
if not instance(sd, ZZ) then error("dv_tropical: seed must be an integer, got " | toString sd);
gfanVersion = (select(lines (runProgram(findProgram("gfan", "gfan _version"), "_version"))#"output", l -> match("^gfan[0-9]", l)))#0;
t0 = currentTime();

out = (if kind == "dv_tropical" then (
    nm := spec#"model";
    if not (instance(nm, String) and member(nm, {"F", "E", "G", "G'", "G''"})) then
        error("dv_tropical: unknown model " | toString nm | "; expected F, E, G, G' or G''");
    I := twoViewModel nm;
    S := if spec#"symmetry" then coordinateSymmetries I else {};
    T := tropicalFan(I, Parametrization => twoViewParametrization nm, Symmetries => S, RandomSeed => sd);
    s := tropicalSummary T;
    new HashTable from {"model" => nm,
        "dim" => s#"dim", "lineality" => s#"lineality", "f_vector" => s#"fVector",
        "multiplicities" => new HashTable from apply(pairs s#"multiplicities", (m, c) -> toString m => c),
        "symmetries" => #S, "rays" => T#"rays", "lineality_space" => T#"lineality",
        "maximal_cones" => T#"maximalCones", "cone_multiplicities" => T#"multiplicities"})
else if kind == "dv_tropical_degree" then (
    desc := spec#"descriptor";
    if not (instance(desc, String) and member(desc, twoViewDescriptors)) then
        error("dv_tropical: unknown descriptor " | toString desc | "; expected one of " | demark(", ", twoViewDescriptors));
    X := twoViewModel desc;
    TX := tropicalFan(X, Parametrization => twoViewParametrization desc, Symmetries => coordinateSymmetries X);
    new HashTable from {"descriptor" => desc, "deg_Xu_tropical" => tropicalDegree(TX, distortionConfiguration desc, RandomSeed => sd)})
else if kind == "dv_theorem44" then (
    R := QQ[a, b, c];
    ex := {("conic21", ideal(a^2 + b^2 - c^2), {1, 2, 3}),
           ("line21", ideal(a + 2*b + 3*c), {1, 2, 3}),
           ("line21_lambda0", ideal(b + 2*c), {1, 2, 3}),
           ("point21", ideal(a - 2*c, b - 3*c), {1, 2, 3}),
           ("conic41", ideal(a^2 + b^2 - c^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}})};
    new HashTable from {"examples" => new HashTable from apply(ex, (name, Xi, u) -> (
        Ti := tropicalFan Xi;
        Ji := distortionIdeal(Xi, u);
        Tu := tropicalFan Ji;
        chk := tropicalDistortionCheck(Ti, Tu, u);
        name => new HashTable from {"agree" => chk#"agree", "dim" => chk#"dimDirect",
            "deg_groebner" => degree Ji, "deg_tropical" => tropicalDegree(Ti, u, RandomSeed => sd)}))})
else error("dv_tropical: unknown kind " | toString kind));

outFile << toJSON merge(out, new HashTable from {"m2_version" => version#"VERSION", "gfan_version" => gfanVersion,
    "seconds" => currentTime() - t0}, (x, y) -> y) << close;
