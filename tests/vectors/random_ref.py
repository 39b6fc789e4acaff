# Independent reference for rotorlab's random numbers (docs/studies.md section 1),
# written from the published algorithms: SplitMix64 (Steele, Lea, Flood 2014;
# Vigna's splitmix64.c) seeds xoshiro256++ (Blackman & Vigna, xoshiro256plusplus.c).
import math, json
M = (1 << 64) - 1
def splitmix64(x):
    while True:
        x = (x + 0x9E3779B97F4A7C15) & M
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
        yield z ^ (z >> 31)
def rotl(x, k): return ((x << k) | (x >> (64 - k))) & M
class Xoshiro256pp:
    def __init__(self, seed):
        g = splitmix64(seed)
        self.s = [next(g) for _ in range(4)]
    def next(self):
        s = self.s
        result = (rotl((s[0] + s[3]) & M, 23) + s[0]) & M
        t = (s[1] << 17) & M
        s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3]
        s[2] ^= t; s[3] = rotl(s[3], 45)
        return result
def stream_seed(seed, stream): return (seed + 0x9E3779B97F4A7C15 * (stream + 1)) & M
def uniform(g): return (g.next() >> 11) * 2.0**-53
def normal(g):
    u1 = uniform(g); u2 = uniform(g)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)
out = {"doc": "SplitMix64-seeded xoshiro256++ (docs/studies.md section 1), computed by tests/vectors/random_ref.py from the published reference algorithms, not from rotorlab. u64 values as decimal strings (exact); uniforms exact; normals via Python's math (libm), compared to 1e-15 relative.",
       "raw": [], "streams": [], "study_draws": []}
for seed in [0, 1, 12345, 0xFFFFFFFFFFFFFFFF]:
    g = Xoshiro256pp(seed)
    out["raw"].append({"seed_from_u64": str(seed), "next_u64": [str(g.next()) for _ in range(5)]})
for seed, stream in [(0, 0), (1, 1000), (7, 16 + 3), (1, 1000 + 3 * 65536 + 2)]:
    g = Xoshiro256pp(stream_seed(seed, stream))
    u = [uniform(g) for _ in range(3)]
    n = [normal(g) for _ in range(2)]
    out["streams"].append({"seed": seed, "stream": stream, "uniform": u, "normal_after": n})
# A study: seed 1, random = [uniform params.m [0.55, 0.75], normal disturbance.scale [1, 0.2], scale duration [0.1] on base 30, seed]
for c, k in [(0, 0), (0, 1), (2, 3)]:
    g = Xoshiro256pp(stream_seed(1, 1000 + c * 65536 + k))
    m = 0.55 + (0.75 - 0.55) * uniform(g)
    sc = 1.0 + 0.2 * normal(g)
    du = 30.0 * (1.0 - 0.1 + 2.0 * 0.1 * uniform(g))
    sd = g.next() >> 11
    out["study_draws"].append({"cell": c, "draw": k, "params.m": m, "disturbance.scale": sc, "duration": du, "random_seed": sd})
print(json.dumps(out, indent=2))
