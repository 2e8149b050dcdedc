#!/bin/bash
# Copied into .gl/ with vct_bench, libepoxy.so.0, libmeshoptimizer.so.2d, the GL loader debs and an
# atrium snapshot (docs/performance.md "How to reproduce"); run there as
# `bash .gl/device_bench.sh [orbit]`. Device benchmark (issue 9):
#   (default) the thesis' Table 7.4 configuration on the atrium, every emittance x raster mode
#             (3 bounces, and 1 bounce with the G-buffer redrawn as the thesis' voxelization
#             frames), GI off, the viewport's light edit, the 1080p/256 target, grid and pixel
#             scaling; `plot_vct_bench.py RESULTS --thesis-table` prints the side-by-side table;
#   orbit     camera-moved frames (vct_bench --orbit) in that configuration, the LOD on/off, and
#             1080p/256 with the gather sub-sampled (not yet run: the device was not lent).
#   readback  issue 9 items 2 and 5: stills' wall vs GPU time at 720p and 4K (float32 read-back),
#             the cone-tracing passes' samples/s against the GPU's 3D sample rate (--texel-rate),
#             and camera moved -> pixels in host memory at 1920x1080 (--orbit, float16 and
#             float32 read-back) with the Preview preset and the thesis' settings.
#   ab        the voxelization A/B of a change: .gl/vct_bench_base (the build before it) and
#             .gl/vct_bench alternating on the thesis' configuration, every emittance x raster
#             mode, each frame saved (--save) and compared by benchmarks/image_relmse.py (copied
#             into .gl/; relMSE <= 1e-3); then the voxelize pass split (bounces 3 / 1 / 0).
#             AB_RASTERS="hardware off" leaves software conservative rasterization out.
#   triangles the triangle scaling (vct_bench --triangles, 57K -> 2M): voxelization with and
#             without the LOD mesh, shadows (--move-lights 1) and G-buffer (--orbit 1) redrawn
#             every frame.
#   soak      issue 10 item 7: GPU memory in use, RSS and memory_bytes over 300 F12-like
#             re-renders of the snapshot at the thesis' settings (vct_bench --soak 300).
# Every vct_bench run prints wall_vs_gpu, readback_median_ms and nonfinite_pixels besides.
# GL=<folder> runs from another folder than .gl (its binaries, debs and snapshot).
GL=${GL:-.gl}
for f in $GL/*.deb; do dpkg -x $f /; done; ldconfig
export LD_LIBRARY_PATH=$PWD/$GL:$LD_LIBRARY_PATH
[ -e /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json ] && export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader > $OUT/gpu.txt 2>&1
# (the preamble plot_vct_bench.py --thesis-table prints: date and GPU)
echo "# date $(date -u +%Y-%m-%dT%H:%MZ); gpu $(cat $OUT/gpu.txt)" >> $OUT/results.txt
B=$GL/vct_bench; S=$GL/atrium.vctb
THESIS="--width 1280 --height 720 --voxels 128 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 32"
run() { name=$1; shift; echo "=== $name $*" >> $OUT/results.txt; timeout 120 $B $S "$@" >> $OUT/results.txt 2>&1; echo "rc $?" >> $OUT/results.txt; }
PREVIEW="--voxels 64 --cones 5 --bounces 2 --step 0.75 --specular 0 --subsample 2 --shadow pcf --shadow-size 1024 --progressive 1"
if [ "${1:-}" = ab ]; then
  for mode in chdr ldr hdr; do
    for raster in ${AB_RASTERS:-hardware off software}; do
      for rep in 1 2; do
        for bin in base new; do
          b=$GL/vct_bench; [ $bin = base ] && b=$GL/vct_bench_base
          echo "=== ab_${mode}_${raster}_${bin}_${rep}" >> $OUT/results.txt
          timeout 120 $b $S $THESIS --mode $mode --raster $raster --subsample 1 --save /tmp/${mode}_${raster}_${bin}.npy >> $OUT/results.txt 2>&1
          echo "rc $?" >> $OUT/results.txt
        done
      done
      echo "=== relmse_${mode}_${raster} (new vs base)" >> $OUT/results.txt
      python3 $GL/image_relmse.py /tmp/${mode}_${raster}_new.npy /tmp/${mode}_${raster}_base.npy >> $OUT/results.txt 2>&1
      echo "rc $?" >> $OUT/results.txt
    done
  done
  for bounces in 1 0; do
    for bin in base new; do
      b=$GL/vct_bench; [ $bin = base ] && b=$GL/vct_bench_base
      echo "=== split_chdr_hardware_bounces${bounces}_${bin}" >> $OUT/results.txt
      timeout 120 $b $S $THESIS --mode chdr --raster hardware --subsample 1 --bounces $bounces >> $OUT/results.txt 2>&1
      echo "rc $?" >> $OUT/results.txt
    done
  done
elif [ "${1:-}" = triangles ]; then
  # 62300 asks the sloppy simplifier for about 57K (it undershoots by ~9 %); 0 = the snapshot's own
  for t in 62300 0 500000 1000000 2000000; do
    for lod in 0.25 0; do
      run "tri_${t}_lod${lod}" $THESIS --mode chdr --raster hardware --subsample 1 --frames 16 --lod $lod \
        --triangles $t --orbit 1 --move-lights 1
    done
  done
elif [ "${1:-}" = readback ]; then
  for wh in "1280 720" "3840 2160"; do set -- $wh
    run "still_${1}x${2}_static" $THESIS --width $1 --height $2 --mode chdr --raster hardware --subsample 1 --revoxelize 0 --frames 16
    run "still_${1}x${2}_revox" $THESIS --width $1 --height $2 --mode chdr --raster hardware --subsample 1 --frames 8
  done
  run texel_thesis_revox $THESIS --mode chdr --raster hardware --subsample 1 --texel-rate 1 --frames 8
  run texel_thesis_orbit $THESIS --mode chdr --raster hardware --subsample 1 --orbit 1 --revoxelize 0 --texel-rate 1
  run texel_hd256_revox --width 1920 --height 1080 --voxels 256 --shadow pcss --bounces 3 --cones 9 --threshold 0.95 --step 0.5 --specular 1 --aperture 0.1745 --frames 8 --mode chdr --raster hardware --subsample 1 --texel-rate 1
  for half in 1 0; do
    run "viewport_1080p_preview_half${half}" --width 1920 --height 1080 $PREVIEW --mode chdr --raster hardware --orbit 1 --revoxelize 0 --frames 32 --half $half
    run "viewport_1080p_thesis_half${half}" $THESIS --width 1920 --height 1080 --mode chdr --raster hardware --subsample 2 --progressive 1 --orbit 1 --revoxelize 0 --half $half
  done
elif [ "${1:-}" = soak ]; then
  run soak_chdr_hardware $THESIS --mode chdr --raster hardware --subsample 1 --soak 300
elif [ "${1:-}" = orbit ]; then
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
      # the thesis' voxelization frames: 1 bounce (its section 7.2), the G-buffer drawn every frame
      run "vox1_${mode}_${raster}" $THESIS --mode $mode --raster $raster --subsample 1 --bounces 1 --orbit 1
    done
    run "vox1_${mode}_hardware_sub2" $THESIS --mode $mode --raster hardware --subsample 2 --bounces 1 --orbit 1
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
