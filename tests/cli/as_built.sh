#!/usr/bin/env bash
# hddcal export-path: the as-built in a project's coordinates, against PROJ's own command-line
# tools on five sites (UTM north and south, a Lambert zone in US survey feet, the British and
# the Swiss grids), and GDAL's ogrinfo on the GeoJSON and KML. Checks per site:
#  - the entry given in WGS84 lands where `cs2cs EPSG:4326 CRS` puts it (1 mm);
#  - every station's latitude and longitude are cs2cs's inverse of its easting and northing
#    (1e-8°, about 1 mm);
#  - the far end lies where the point scale and convergence `proj -V` gives at the entry (in the
#    CRS's own datum, by `invproj`) put it
#    (ground offsets turned by −γ, scaled by k and the elevation factor R/(R + h): 1 mm), its
#    elevation the entry's less its TVD;
# and a CRS PROJ does not know, a geographic one, two entries: one line each, no output.
set -eu
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
cd "$tmp"
# A bore of 1 km at 30° true, level at 6 m below the entry after a 60 m drop, its covariance
# growing along it.
/usr/bin/python3 - > bore.path.csv <<'PY'
import math
print("md,north_m,east_m,tvd_m,nn_m2,ee_m2,vv_m2,ne_m2,nv_m2,ev_m2,inclination_deg,azimuth_true_deg")
az = math.radians(30.0)
for k in range(101):
    s = 10.0 * k
    tvd = 6.0 * min(s, 60.0) / 60.0
    h = math.sqrt(max(s * s - tvd * tvd, 0.0))
    v = 1e-4 * (1 + k)
    print(f"{s:.4f},{h * math.cos(az):.4f},{h * math.sin(az):.4f},{tvd:.4f},{v:.6f},{2 * v:.6f},{v:.6f},{0.3 * v:.6f},0,0,"
          f"{84.3 if s < 60 else 90.0},30.0")
PY
site() {  # CODE LAT LON ELEVATION
  local code=$1 lat=$2 lon=$3 elev=$4
  "$bin" export-path bore.path.csv --crs "EPSG:$code" --entry-latlon "$lat,$lon,$elev" -o "s$code.csv" > "s$code.txt"
  echo "$lat $lon" | cs2cs -f %.6f "EPSG:4326" "EPSG:$code" > "entry$code.txt"
  tail -n +2 "s$code.csv" | cut -d, -f5,6 | tr , ' ' | cs2cs -f %.10f "EPSG:$code" "EPSG:4326" > "inv$code.txt"
  local ps
  ps=$(projinfo -o PROJ -q "EPSG:$code" | sed 's/+type=crs//; s/+towgs84=[^ ]*//')
  # The factors at the entry in the CRS's own datum (invproj: the projection alone).
  local en
  en=$(sed -n 's/^entry: easting \([-0-9.]*\), northing \([-0-9.]*\),.*/\1 \2/p' "s$code.txt")
  # shellcheck disable=SC2086
  echo "$en" | invproj -f %.12f $ps | proj -V $ps > "factors$code.txt"
  /usr/bin/python3 - "$code" "$lat" "$elev" <<'PY' && ok "EPSG:$code: entry, every station and the far end as PROJ's tools put them" || ko "EPSG:$code"
import csv, math, re, sys
code, lat, elev = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rows = list(csv.DictReader(open(f"s{code}.csv")))
unit = [k for k in rows[0] if k.startswith("easting_")][0][len("easting_"):]
to_m = {"m": 1.0, "ft": 0.3048, "us_ft": 1200 / 3937}[unit]
out = open(f"s{code}.txt").read()
e0, n0 = map(float, re.search(r"entry: easting ([-\d.]+), northing ([-\d.]+)", out).groups())
ce, cn = map(float, open(f"entry{code}.txt").read().split()[:2])
assert abs(e0 - ce) * to_m < 1e-3 and abs(n0 - cn) * to_m < 1e-3, (e0, n0, ce, cn)
for r, line in zip(rows, open(f"inv{code}.txt")):
    la, lo = map(float, line.split()[:2])
    assert abs(la - float(r["latitude_deg"])) < 1e-8 and abs(lo - float(r["longitude_deg"])) < 1e-8, (r, line)
f = open(f"factors{code}.txt").read()
k = float(re.search(r"Parallel scale \(k\) : ([\d.]+)", f).group(1))
g = math.radians(float(re.search(r"Convergence : .*\[ ([-\d.]+) \]", f).group(1)))
a, fl = 6378137.0, 1 / 298.257223563
e2 = fl * (2 - fl); w = 1 - e2 * math.sin(math.radians(lat)) ** 2
R = math.sqrt(a / math.sqrt(w) * a * (1 - e2) / w ** 1.5)
s = k * R / (R + elev) / to_m
end = rows[-1]
n, e = float(end["north_m"]), float(end["east_m"])
E = e0 + s * (e * math.cos(g) - n * math.sin(g))
N = n0 + s * (n * math.cos(g) + e * math.sin(g))
got_e, got_n = float(end[f"easting_{unit}"]), float(end[f"northing_{unit}"])
assert abs(E - got_e) * to_m < 1e-3 and abs(N - got_n) * to_m < 1e-3, (E, N, got_e, got_n, k, g)
assert abs(float(end["elevation_m"]) - (elev - float(end["tvd_m"]))) < 1e-4
print(f"EPSG:{code}: k {k}, γ {math.degrees(g):.5f}°, unit {unit}")
PY
}
site 32633 48.7571 13.2017 312.5
site 32718 -12.05 -77.04 150
site 2229 34.05 -118.25 90
site 27700 51.5 -0.12 20
site 2056 46.95 7.45 540
check "US survey feet named in the columns" grep -q "easting_us_ft,northing_us_ft" s2229.csv

# GeoJSON and KML as GDAL reads them: the path, the band and every station.
"$bin" export-path bore.path.csv --crs EPSG:32633 --entry-latlon 48.7571,13.2017,312.5 --format geojson -o b.geojson > /dev/null
"$bin" export-path bore.path.csv --crs EPSG:32633 --entry-latlon 48.7571,13.2017,312.5 --format kml -o b.kml > /dev/null
check "ogrinfo reads the GeoJSON: 103 features (path, band, 101 stations)" \
  sh -c 'ogrinfo -ro -so -al b.geojson | grep -q "Feature Count: 103"'
check "ogrinfo reads the KML: the path and the band" sh -c 'ogrinfo -ro -so -al b.kml | grep -q "Feature Count: 2"'
ogrinfo -ro -al b.geojson > b.geojson.txt
/usr/bin/python3 - <<'PY' && ok "the GeoJSON's line as the CSV's stations (1e-9°), the band a polygon" || ko "GeoJSON geometry"
import csv, re
rows = list(csv.DictReader(open("s32633.csv")))
t = open("b.geojson.txt").read()
line = re.search(r"LINESTRING Z \(([^)]*)\)", t).group(1).split(",")
assert len(line) == len(rows)
for r, p in zip(rows, line):
    lo, la, z = map(float, p.split())
    assert abs(lo - float(r["longitude_deg"])) < 1e-9 and abs(la - float(r["latitude_deg"])) < 1e-9
    assert abs(z - float(r["elevation_m"])) < 1e-3
assert "POLYGON" in t
PY

# A job writes its as-built (JOB.json as_built, the entry from its site): every format, the
# path's stations, the site where cs2cs puts it.
"$bin" simulate --job job --seed 3 > /dev/null
/usr/bin/python3 - <<'PY'
import json
j = json.load(open("job/job.json"))
j["as_built"] = {"crs": "EPSG:32736"}
json.dump(j, open("job/job.json", "w"))
PY
"$bin" job job/job.json -o out -q > /dev/null
check "the job wrote its as-built in every format"   sh -c 'for e in csv geojson kml dxf xml; do test -s out/as-built.$e || exit 1; done'
check "ogrinfo reads the job's GeoJSON" sh -c 'ogrinfo -ro -so -al out/as-built.geojson | grep -q "Feature Count"'
site=$(/usr/bin/python3 -c "import json; s=json.load(open('job/job.json'))['site']; print(s['latitude_deg'], s['longitude_deg'])")
echo "$site" | cs2cs -f %.6f EPSG:4326 EPSG:32736 > site.txt
/usr/bin/python3 - <<'PY' && ok "the job's as-built: one row per path station, the origin at the site (1 mm)" || ko "job as-built"
import csv, json, math
rows = list(csv.DictReader(open("out/as-built.csv")))
path = list(csv.DictReader(open("out/path.csv")))
assert len(rows) == len(path)
e0, n0 = map(float, open("site.txt").read().split()[:2])
g = json.load(open("out/as-built.geojson"))["features"][0]["properties"]
assert abs(g["entry"]["easting"] - e0) < 1e-3 and abs(g["entry"]["northing"] - n0) < 1e-3, (g["entry"], e0, n0)
for r, p in zip(rows, path):
    assert abs(float(r["north_m"]) - float(p["north_m"])) < 1e-3 and abs(float(r["tvd_m"]) - float(p["tvd_m"])) < 1e-3
PY

# Refusals: one line, non-zero, no output.
for bad in "--crs EPSG:999999 --entry 1,2,3" "--crs EPSG:4326 --entry 1,2,3" \
           "--crs EPSG:32633 --entry 500000,5400000,0 --entry-latlon 48,15,0"; do
  # shellcheck disable=SC2086
  if "$bin" export-path bore.path.csv $bad -o refused.csv > out.txt 2> err.txt; then
    ko "accepted: $bad"
  elif [ -e refused.csv ] || [ "$(wc -l < err.txt)" != 1 ]; then
    ko "refusal of $bad: $(cat err.txt)"
  else
    ok "refused in one line: $bad: $(cat err.txt)"
  fi
done
finish
