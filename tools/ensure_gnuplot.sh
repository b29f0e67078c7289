# Sourced by the plot scripts: installs gnuplot (Debian: gnuplot-nox) if it is missing,
# as root or through sudo. Plots are for people; CI never draws them.
if ! command -v gnuplot >/dev/null; then
  if [ "$(id -u)" = 0 ]; then apt-get install -y -q gnuplot-nox >/dev/null; else sudo apt-get install -y -q gnuplot-nox >/dev/null; fi
fi
