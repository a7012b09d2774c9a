# Shared settings of the YADE build (sourced by tools/build.sh and the launchers).
# Changing YADE_CMAKE_OPTIONS changes the cache key, so a new YADE is built beside the old one.
YADE_VERSION="2025.2.0"
YADE_SHA256="42702372251bf5e8f07a364bdf30533a1318947e4db90435b1f89293dc029156"

# Minimal YADE: all optional features off (no GUI, CGAL, VTK, MPI, flow engines...), OpenMP and
# boost::log on, with LOG_DEBUG / LOG_TRACE compiled out (MAX_LOG_LEVEL=4, what YADE's CMake advises
# for production: with its default 5, the LOG_DEBUG lines inside Ig2_Facet_Sphere_ScGeom::go ran
# boost::log's filter at every sphere-facet pair and step: -13 % per step on the gear die, -3 % on
# the cylinder; README).  The unity build compiles batches of 16 of YADE's own sources as one translation unit
# (12 % less than batches of 8, docs/getting-started.rst):
# the heavy headers (boost::python, boost::serialization, Eigen) are parsed once per batch
# instead of once per file, which is what makes the fresh build fit the 30-minute budget.
YADE_CMAKE_OPTIONS=(
    -DCMAKE_BUILD_TYPE=Release
    -DDISABLE_ALL=ON
    -DENABLE_OPENMP=ON
    -DENABLE_LOGGER=ON
    -DMAX_LOG_LEVEL=4
    -DLIBRARY_OUTPUT_PATH=lib
    -DCMAKE_UNITY_BUILD=ON
    -DCMAKE_UNITY_BUILD_BATCH_SIZE=16
    -DDISABLE_SAVE_TEMPS=ON
)

# Sources of YADE's pkg/dem and preprocessing/dem that yade_ext never compiles (patch 0003): laws and engines
# no yade_ext scene, test or benchmark runs (capillarity, cohesive-jointed, concrete, lubrication, Luding,
# mortar, wire, the triaxial and periodic controllers...) and two preprocessors. What stays is what our
# scenes use (NewtonIntegrator, ScGeom, the Ig2 of spheres, facets, walls and boxes, FrictPhys, Hertz-Mindlin
# for the LIGGGHTS comparison) and everything YADE's own core, Shop, utils and Python wrapper include.
# This takes about 800 of the build's 3135 CPU-s (-25 %). YADE_EXT_FULL_YADE=1 builds all of YADE instead (another
# cache key, so the two builds live side by side; export it for every tools/*.sh run).
YADE_EXCLUDED_SOURCES=(
    pkg/dem/BubbleMat.cpp pkg/dem/CapillarityEngine.cpp pkg/dem/CapillaryPhysDelaunay.cpp
    pkg/dem/CapillaryStressRecorder.cpp pkg/dem/ConcretePM.cpp pkg/dem/Disp2DPropLoadEngine.cpp
    pkg/dem/DomainLimiter.cpp pkg/dem/FacetTopologyAnalyzer.cpp pkg/dem/FlatGridCollider.cpp
    pkg/dem/ForceTorqueRecorder.cpp pkg/dem/FrictViscoPM.cpp
    pkg/dem/GeneralIntegratorInsertionSortCollider.cpp pkg/dem/HertzMindlinExtended.cpp
    pkg/dem/InelastCohFrictPM.cpp pkg/dem/Integrator.cpp pkg/dem/Ip2_ElastMat.cpp
    pkg/dem/JointedCohesiveFrictionalPM.cpp pkg/dem/KinemC__Engine.cpp pkg/dem/KinemSimpleShearBox.cpp
    pkg/dem/L3Geom.cpp pkg/dem/Law2_ScGeom_CapillaryPhys_Capillarity.cpp pkg/dem/Lubrication.cpp
    pkg/dem/LubricationWithPotential.cpp pkg/dem/LudingPM.cpp pkg/dem/MeasureCapStress.cpp
    pkg/dem/MicroMacroAnalyser.cpp pkg/dem/MortarMat.cpp pkg/dem/PDFEngine.cpp pkg/dem/PeriIsoCompressor.cpp
    pkg/dem/RungeKuttaCashKarp54Integrator.cpp pkg/dem/SampleCapillaryPressureEngine.cpp
    pkg/dem/SpheresFactory.cpp pkg/dem/TesselationWrapper.cpp pkg/dem/ThreeDTriaxialEngine.cpp
    pkg/dem/TriaxialCompressionEngine.cpp pkg/dem/TriaxialStateRecorder.cpp
    pkg/dem/TriaxialStressController.cpp pkg/dem/UnbalancedForceCallbacks.cpp pkg/dem/UniaxialStrainer.cpp
    pkg/dem/ViscoElasticSupport.cpp pkg/dem/ViscoelasticCapillarPM.cpp pkg/dem/WirePM.cpp
    preprocessing/dem/SimpleShear.cpp preprocessing/dem/TriaxialTest.cpp
)
if [[ "${YADE_EXT_FULL_YADE:-0}" != 1 ]]; then
    YADE_CMAKE_OPTIONS+=("-DYADE_EXT_EXCLUDE_SOURCES=$(IFS=,; echo "${YADE_EXCLUDED_SOURCES[*]}")")
fi

YADE_CACHE_ROOT="${YADE_EXT_CACHE:-/var/cache/yade_ext}"
# Patches applied to YADE's source before the build (tools/yade-patches/*.patch, in name order; each
# says why in its own comments). They are part of the cache key: a changed patch set builds anew.
YADE_PATCH_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/yade-patches"
YADE_PATCHES_HASH="$(cat "$YADE_PATCH_DIR"/*.patch 2>/dev/null | sha256sum | cut -c1-12)"
YADE_KEY="yade-${YADE_VERSION}-$( { printf '%s\n' "${YADE_CMAKE_OPTIONS[@]}"; echo "patches $YADE_PATCHES_HASH"; } | sha256sum | cut -c1-12)"
YADE_DIR="$YADE_CACHE_ROOT/$YADE_KEY"
YADE_SRC="$YADE_DIR/src"
YADE_BUILD="$YADE_DIR/build"
YADE_INSTALL="$YADE_DIR/install"
YADE_LIBDIR="$YADE_INSTALL/lib/yade-${YADE_VERSION}"
YADE_STAMP="$YADE_DIR/.complete"
