#!/bin/bash
# Copied into .gl/ with vct_bench, libepoxy.so.0, libmeshoptimizer.so.2d, the GL loader debs and an
# atrium snapshot (docs/performance.md "How to reproduce"); run there as
# `bash .gl/device_bench.sh [orbit]`. Device benchmark (issue 9):
#   (default) the thesis' Table 7.4 configuration on the atrium, every emittance x raster mode,
#             GI off, the viewport's light edit, the 1080p/256 target, grid and pixel scaling;
#   orbit     camera-moved frames (vct_bench --orbit) in that configuration, the LOD on/off, and
#             1080p/256 with the gather sub-sampled (not yet run: the device was not lent).
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
export LD_LIBRARY_PATH=$PWD/.gl:$LD_LIBRARY_PATH
[ -e /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json ] && export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader > $OUT/gpu.txt 2>&1
B=.gl/vct_bench; S=.gl/atrium.vctb
THESIS="--width 1280 --height 720 --voxels 128 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32"
run() { name=$1; shift; echo "=== $name $*" >> $OUT/results.txt; timeout 120 $B $S "$@" >> $OUT/results.txt 2>&1; echo "rc $?" >> $OUT/results.txt; }
if [ "${1:-}" = orbit ]; then
  for mode in ldr chdr hdr; do
    run "vox_orbit_${mode}_hardware" $THESIS --mode $mode --raster hardware --subsample 1 --orbit 1
    run "vox_orbit_${mode}_off" $THESIS --mode $mode --raster off --subsample 1 --orbit 1
    run "orbit_${mode}_sub1" $THESIS --mode $mode --raster hardware --subsample 1 --orbit 1 --revoxelize 0
    run "orbit_${mode}_sub2" $THESIS --mode $mode --raster hardware --subsample 2 --orbit 1 --revoxelize 0
  done
  for lod in 0 0.25; do run "lod_${lod}_chdr_off" $THESIS --mode chdr --raster off --subsample 1 --lod $lod; run "lod_${lod}_chdr_hw" $THESIS --mode chdr --raster hardware --subsample 1 --lod $lod; done
  run hd256_orbit_sub1 --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 1 --revoxelize 0 --orbit 1
  run hd256_orbit_sub2 --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 2 --revoxelize 0 --orbit 1
  run hd256_orbit_sub2_lightedit --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 2 --revoxelize 0 --progressive 1 --light-edit 1
else
  for mode in ldr chdr hdr; do
    for raster in off software hardware; do
      run "thesis_${mode}_${raster}" $THESIS --mode $mode --raster $raster --subsample 1
    done
    run "thesis_${mode}_hardware_sub2" $THESIS --mode $mode --raster hardware --subsample 2
    run "lightedit_${mode}" $THESIS --mode $mode --raster hardware --subsample 2 --progressive 1 --light-edit 1 --revoxelize 0
    run "lightedit_${mode}_sub1" $THESIS --mode $mode --raster hardware --subsample 1 --progressive 1 --light-edit 1 --revoxelize 0
  done
  run thesis_gi_off $THESIS --gi 0
  run orbit_chdr $THESIS --mode chdr --raster hardware --subsample 1 --revoxelize 0
  run hd256_chdr --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 1
  run hd256_chdr_static --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 1 --revoxelize 0
  run hd256_chdr_sub2_static --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32 --mode chdr --raster hardware --subsample 2 --revoxelize 0
  for v in 32 64 128 256 512; do run "grid_$v" --width 1280 --height 720 --voxels $v --mode chdr --raster hardware --bounces 3 --cones 9 --frames 16; done
  for wh in "640 360" "1280 720" "1920 1080" "3840 2160"; do set -- $wh; run "pixels_${1}x${2}" --width $1 --height $2 --voxels 128 --mode chdr --raster hardware --bounces 3 --cones 9 --frames 16 --revoxelize 0; done
fi
true
