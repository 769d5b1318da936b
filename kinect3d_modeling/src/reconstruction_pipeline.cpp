#include "kinect3d_modeling/reconstruction_pipeline.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

SegmentationMode parseSegmentationMode(const std::string& name) {
  if (name == "auto") return SegmentationMode::kAuto;
  if (name == "on") return SegmentationMode::kOn;
  if (name == "off") return SegmentationMode::kOff;
  throw InputError("segmentation mode '" + name + "' is not one of auto, on, off");
}

KeptFrame parseKeptFrame(const std::string& name) {
  if (name == "none") return KeptFrame::kNone;
  if (name == "denoised") return KeptFrame::kDenoised;
  if (name == "registered") return KeptFrame::kRegistered;
  throw InputError("kept frame '" + name + "' is not one of none, denoised, registered");
}

RGBDFrame cropToObject(const RGBDFrame& frame, int margin) {
  cv::Mat object = frame.depth == frame.depth;  // NaN compares false
  if (frame.hasMask()) object &= frame.mask > 0;
  cv::Rect roi = cv::boundingRect(object);
  RGBDFrame crop;
  crop.stamp = frame.stamp;
  crop.view_id = frame.view_id;
  crop.steps = frame.steps;
  crop.intrinsics = frame.intrinsics;
  if (roi.area() > 0) {
    roi = cv::Rect(roi.x - margin, roi.y - margin, roi.width + 2 * margin, roi.height + 2 * margin) &
          cv::Rect(0, 0, frame.width(), frame.height());
  } else {
    roi = cv::Rect();
  }
  crop.depth = roi.area() > 0 ? frame.depth(roi).clone() : cv::Mat(0, 0, CV_32FC1);
  if (frame.hasColor() && roi.area() > 0) crop.rgb = frame.rgb(roi).clone();
  if (frame.hasMask() && roi.area() > 0) crop.mask = frame.mask(roi).clone();
  crop.intrinsics.width = roi.width;
  crop.intrinsics.height = roi.height;
  crop.intrinsics.cx -= roi.x;
  crop.intrinsics.cy -= roi.y;
  return crop;
}

ReconstructionPipeline::ReconstructionPipeline(const ReconstructionPipelineParameters& parameters)
    : parameters_(parameters),
      segmenter_(parameters.segmenter),
      denoiser_(parameters.denoiser),
      superres_(parameters.superres),
      registration_(parameters.registration) {}

void ReconstructionPipeline::prepare(const RGBDFrame& input, PreparedView& prepared) const {
  prepareWith(segmenter_, denoiser_, superres_, input, prepared);
}

void ReconstructionPipeline::prepareWith(const GreenScreenSegmenter& segmenter, const DepthDenoiser& denoiser,
                                         const DepthSuperResolution& superres, const RGBDFrame& input,
                                         PreparedView& prepared) const {
  prepared = PreparedView();
  ViewOutcome& outcome = prepared.outcome;
  outcome.view_id = input.view_id;
  RGBDFrame& frame = prepared.frame;
  frame = input;
  try {
    frame.validate("view " + std::to_string(input.view_id));

    const bool segment = parameters_.segmentation == SegmentationMode::kOn ||
                         (parameters_.segmentation == SegmentationMode::kAuto && !frame.hasMask());
    if (segment) {
      auto start = std::chrono::steady_clock::now();
      RGBDFrame segmented;
      const SegmentationResult result = segmenter.compute(frame, segmented);
      outcome.milliseconds["segmentation"] = millisecondsSince(start);
      if (!result.ok()) {
        // Registering the whole scene (screen and turntable included) would give a wrong model; keep the
        // view out of it and say why.
        outcome.status = "segmentation failed: " + result.message;
        prepared.failed = true;
        return;
      }
      frame = std::move(segmented);
    }

    if (parameters_.denoiser.method != DenoiseMethod::kNone) {
      auto start = std::chrono::steady_clock::now();
      RGBDFrame denoised;
      denoiser.compute(frame, denoised);
      frame = std::move(denoised);
      outcome.milliseconds["denoise"] = millisecondsSince(start);
    }

    if (parameters_.kept_frame == KeptFrame::kDenoised) {
      outcome.frame = std::make_shared<const RGBDFrame>(cropToObject(frame, parameters_.kept_frame_margin));
    }

    if (parameters_.superres.factor > 1) {
      auto start = std::chrono::steady_clock::now();
      cv::Mat edges;
      if (frame.hasColor() && parameters_.superres.method == SuperResolutionMethod::kEdgeAwareWls) {
        edges = superResolutionEdges(frame.rgb, frame.depth, parameters_.denoiser.edges);
      }
      RGBDFrame upsampled;
      superres.compute(frame, edges, upsampled);
      frame = std::move(upsampled);
      outcome.milliseconds["superres"] = millisecondsSince(start);
    }
  } catch (const InputError& e) {
    outcome.status = e.what();
    prepared.failed = true;
  }
}

void ReconstructionPipeline::addView(const RGBDFrame& input, ViewOutcome& outcome) {
  PreparedView prepared;
  prepare(input, prepared);
  addPrepared(std::move(prepared), outcome);
}

void ReconstructionPipeline::addPrepared(PreparedView&& prepared, ViewOutcome& outcome) {
  outcome = std::move(prepared.outcome);
  const RGBDFrame& frame = prepared.frame;
  if (prepared.failed) {
    outcome.registered = false;
    outcomes_.push_back(outcome);
    features_.emplace_back();
    return;
  }
  try {
    auto start = std::chrono::steady_clock::now();
    registration_.addView(frame, outcome.registration);
    outcome.milliseconds["registration"] = millisecondsSince(start);
    outcome.registered = outcome.registration.result.success;
    outcome.status = outcome.registration.result.status;
    outcome.pose = outcome.registration.pose;
    outcome.pose_status = outcome.registered ? ViewPoseStatus::kRegistered : ViewPoseStatus::kFailed;
    if (parameters_.kept_frame == KeptFrame::kRegistered) {
      outcome.frame = std::make_shared<const RGBDFrame>(cropToObject(frame, parameters_.kept_frame_margin));
    }
  } catch (const InputError& e) {
    outcome.registered = false;
    outcome.status = e.what();
  }
  outcomes_.push_back(outcome);
  // The loop edge's SIFT features: registration's own, or (registration without SIFT) extracted here.
  // Failed views keep theirs too: the pose graph's second chance matches them with their neighbours.
  std::shared_ptr<const SiftFeatures> features = outcome.registration.features;
  if (outcome.registration.cloud && !features && frame.hasColor()) {
    auto extracted = std::make_shared<SiftFeatures>();
    SiftFeatureMatcher(parameters_.alignment.sift).extract(frame, *extracted);
    features = extracted;
  }
  features_.push_back(outcome.registration.cloud ? features : nullptr);
}

void ReconstructionPipeline::addViews(const std::function<bool(RGBDFrame&)>& next,
                                      const std::function<void(const ViewOutcome&)>& done, size_t ahead,
                                      int preparers) {
  const size_t workers = static_cast<size_t>(std::max(1, preparers));
  ahead = std::max(ahead, workers);
  // Each preparing thread has stages of its own (their scratch buffers are not shared); copies compute what
  // the originals do. Views are numbered in the order `next` gives them (one call at a time, under the lock)
  // and registered in that order on this thread, so the outcomes do not depend on which thread prepared a
  // view or when it finished.
  struct Stages {
    GreenScreenSegmenter segmenter;
    DepthDenoiser denoiser;
    DepthSuperResolution superres;
  };
  std::vector<Stages> stages(workers, Stages{segmenter_, denoiser_, superres_});
  std::mutex mutex;  // the queue and the counts below
  std::condition_variable changed;
  std::map<size_t, PreparedView> ready;  // by sequence number
  size_t reserved = 0, registered = 0, running = workers;
  bool exhausted = false, stop = false;
  std::exception_ptr error;
  // Reading has a lock of its own, so a thread reading a frame never keeps this one from the queue.
  std::mutex read_mutex;
  size_t taken = 0;  // frames `next` gave, the next one's sequence number
  bool read_end = false;
  auto work = [&](Stages& own) {
    try {
      while (true) {
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock, [&] { return stop || exhausted || reserved - registered < ahead; });
          if (stop || exhausted) break;
          ++reserved;
        }
        RGBDFrame frame;
        size_t sequence = 0;
        bool got = false;
        {
          std::lock_guard<std::mutex> read_lock(read_mutex);
          if (!read_end) {
            try {
              got = next(frame);
            } catch (...) {
              read_end = true;
              throw;
            }
            if (got) sequence = taken++;
            read_end = !got;
          }
        }
        if (!got) {
          std::lock_guard<std::mutex> lock(mutex);
          exhausted = true;
          changed.notify_all();
          break;
        }
        PreparedView prepared;
        prepareWith(own.segmenter, own.denoiser, own.superres, frame, prepared);
        std::lock_guard<std::mutex> lock(mutex);
        ready.emplace(sequence, std::move(prepared));
        changed.notify_all();
      }
    } catch (...) {
      // Stop taking views; those numbered before the failure are still registered.
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      exhausted = true;
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    changed.notify_all();
  };
  std::vector<std::thread> threads;
  for (size_t w = 0; w < workers; ++w) threads.emplace_back(work, std::ref(stages[w]));
  auto joinAll = [&] {
    for (std::thread& t : threads) t.join();
  };
  try {
    while (true) {
      PreparedView prepared;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return ready.count(registered) > 0 || running == 0; });
        auto it = ready.find(registered);
        if (it == ready.end()) break;  // every thread has ended and this view will not come
        prepared = std::move(it->second);
        ready.erase(it);
        ++registered;
        changed.notify_all();
      }
      ViewOutcome outcome;
      addPrepared(std::move(prepared), outcome);
      done(outcome);
    }
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
      changed.notify_all();
    }
    joinAll();
    throw;
  }
  joinAll();
  if (error) std::rethrow_exception(error);
}

void ReconstructionPipeline::align(GlobalAlignmentResult& result) {
  std::vector<AlignmentView> views;
  std::vector<size_t> index;  // outcome of each alignment view
  for (size_t i = 0; i < outcomes_.size(); ++i) {
    const ViewOutcome& o = outcomes_[i];
    if (!o.registration.cloud) continue;  // never reached registration (segmentation or input failed)
    AlignmentView v;
    v.view_id = o.view_id;
    v.pose = o.registration.pose;
    v.cloud = o.registration.cloud;
    v.registered = o.registered;
    v.features = features_[i];
    views.push_back(v);
    index.push_back(i);
  }
  GlobalAlignment(parameters_.alignment).compute(views, result);
  for (size_t k = 0; k < index.size(); ++k) {
    ViewOutcome& o = outcomes_[index[k]];
    o.pose = result.poses[k];
    o.pose_status = result.view_status[k];
    o.pose_message = result.view_message[k];
  }
}

}  // namespace kinect3d
