-- dv_sections.m2: deg X_[u] of a row of Tables 1-3 as the number of points of X_[u] on random
-- linear spaces of complementary dimension (sectionDegree), one per seed.
--
--   M2 --script driver/m2/dv_sections.m2 SPEC.json OUT.json
--
-- SPEC (read with M2's JSON package, data only): {"descriptor": "lambda+E+lambda",
-- "field": 32003, "seeds": [1, 2]}.  OUT: {"m2_version", "descriptor", "sections": {seed: {...}}}.

needsPackage "JSON";
repoRoot = realpath(currentFileDirectory | "../..") | "/";
needsPackage("DistortionVarieties", FileName => repoRoot | "DistortionVarieties.m2");

spec = fromJSON get scriptCommandLine#1;
outFile = scriptCommandLine#2;
desc = spec#"descriptor";
p = spec#"field";
seeds = spec#"seeds";
if not (instance(desc, String) and member(desc, twoViewDescriptors)) then
    error("dv_sections: unknown descriptor " | toString desc | "; expected one of " | demark(", ", twoViewDescriptors));
if not (instance(p, ZZ) and p > 1 and isPrime p) then error("dv_sections: field must be a prime, got " | toString p);
for s in seeds do if not instance(s, ZZ) then error("dv_sections: seeds must be integers, got " | toString s);

J = distortionIdeal(twoViewModel desc, distortionConfiguration desc);
sections = new HashTable from apply(seeds, s -> toString s => (
    t := cpuTime();
    d := sectionDegree(J, RandomSeed => s, CoefficientRing => ZZ/p);
    new HashTable from {"deg_Xu_section" => d, "ms" => round(1000 * (cpuTime() - t))}));
out = new HashTable from {"m2_version" => version#"VERSION", "descriptor" => desc, "field" => p,
    "sections" => sections};
outFile << toJSON out << close;
