// kinect3d segment DIR --out DIR2: green-screen segmentation (thesis 3.2.1) of every view of a views
// folder, TUM folder or bag; writes a views folder with mask/ and depth masked to the object.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/command.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/frame_source.h"
#include "kinect3d_capture/green_screen_segmenter.h"
#include "kinect3d_capture/views_folder.h"
#include "ros/bag_frame_source.h"

namespace fs = std::filesystem;

namespace kinect3d::cli {
namespace {

int runSegment(int argc, char** argv) {
  po::options_description options("segment options (the segmentation node's parameters)");
  std::string in, out;
  GreenScreenSegmenter::Parameters p;
  options.add_options()("input", po::value(&in)->required(), "views folder, TUM RGB-D folder or .bag")(
      "out", po::value(&out)->required(), "views folder to write (rgb/, masked depth/, mask/, camera.yaml)")(
      "background_hue", po::value(&p.background_hue)->default_value(p.background_hue), "screen hue in degrees")(
      "auto_hue", po::bool_switch(&p.auto_hue), "estimate the screen hue from the image border")(
      "auto_hue_min", po::value(&p.auto_hue_min)->default_value(p.auto_hue_min), "lowest hue an estimate may take")(
      "auto_hue_max", po::value(&p.auto_hue_max)->default_value(p.auto_hue_max), "highest hue an estimate may take")(
      "hue_tolerance", po::value(&p.hue_tolerance)->default_value(p.hue_tolerance), "half-width of the hue band (deg)")(
      "min_saturation", po::value(&p.min_saturation)->default_value(p.min_saturation),
      "minimum saturation of a background pixel")("min_chroma", po::value(&p.min_chroma)->default_value(p.min_chroma),
                                                  "minimum s*v of a background pixel")(
      "border_width", po::value(&p.border_width)->default_value(p.border_width),
      "border band that must show the screen (fraction of the shorter side)")(
      "min_border_support", po::value(&p.min_border_support)->default_value(p.min_border_support),
      "fraction of the border band that must be background")(
      "close_radius", po::value(&p.close_radius)->default_value(p.close_radius), "morphological closing radius (px)")(
      "largest_component", po::value(&p.largest_component)->default_value(p.largest_component),
      "keep only the largest object component")("min_object_fraction",
                                                po::value(&p.min_object_fraction)->default_value(p.min_object_fraction),
                                                "smallest object (fraction of the image)");
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "segment DIR --out DIR2 [options]", options, pos, &vm)) return 0;

  std::unique_ptr<FrameSource> source;
  if (isBagPath(in)) {
    source = std::make_unique<BagFrameSource>(in);
  } else {
    source = openFrameFolder(in);
  }
  const GreenScreenSegmenter segmenter(p);
  ViewsFolderWriter writer(out, source->intrinsics());
  size_t segmented = 0;
  for (size_t i = 0; i < source->size(); ++i) {
    RGBDFrame frame = source->read(i), result_frame;
    frame.mask.release();
    const SegmentationResult r = segmenter.compute(frame, result_frame);
    result_frame.view_id = static_cast<uint32_t>(i);
    writer.write(result_frame);
    segmented += r.ok();
    std::printf("view %zu: %s\n", i, r.message.c_str());
  }
  if (const auto* views = dynamic_cast<const ViewsFolder*>(source.get())) {
    if (views->hasPoses()) writer.writePoses(views->poses());
    if (!views->referencePath().empty()) {
      fs::copy_file(views->referencePath(), fs::path(out) / "reference.ply", fs::copy_options::overwrite_existing);
    }
  }
  std::printf("%s: %zu of %zu views segmented\n", out.c_str(), segmented, source->size());
  return segmented == source->size() ? 0 : 3;
}

}  // namespace

KINECT3D_COMMAND("segment", "green-screen segmentation of a folder: masks and masked depth", runSegment);

}  // namespace kinect3d::cli
