#include "pa10/io/urdf_io.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/io/robot_io.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string_view>
#include <vector>

namespace pa10::io {
namespace {

/// Collects urdfdom's messages (console_bridge) while it parses, so that its reason goes into the
/// error instead of stderr.
class Capture : public console_bridge::OutputHandler {
 public:
  Capture() { console_bridge::useOutputHandler(this); }
  ~Capture() override { console_bridge::restorePreviousOutputHandler(); }
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) text_ += (text_.empty() ? "" : "; ") + text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return T;
}

std::string type_name(int t) {
  switch (t) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

/// The <robot> element as urdfdom is to read it, after a check of its joints: a loop among them
/// (a link its own ancestor, through the joints' <parent> and <child>) is refused here, naming the
/// joint that closes it and its line. urdfdom builds its tree of shared pointers before it checks
/// it and, refusing a loop, leaks that tree (the URDF fuzzer found it), and it names no joint.
/// Text that is not well-formed XML, or whose root element is not <robot>, is refused too; and
/// urdfdom reads the element as TinyXML2 printed it, not the text, because its own TinyXML reads
/// some malformed text (a byte 0x7f in a name, a second root) otherwise than this check did.
std::string checked_robot_xml(const std::string& xml, const std::string& origin) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw FileError(origin, doc.ErrorLineNum(), "", std::string("not well-formed XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : doc.ErrorName()));
  }
  tinyxml2::XMLElement* robot = doc.RootElement();
  if (!robot || std::string_view(robot->Name()) != "robot") {
    throw FileError(origin, robot ? robot->GetLineNum() : 0, "", "not a URDF: its root element is not <robot>");
  }
  // urdfdom refuses a <robot> without a name (example-robot-data's UR3 has none); the file's
  // name is the arm's then, as a user would call it.
  if (const char* name = robot->Attribute("name"); name == nullptr || *name == '\0') {
    const std::string stem = std::filesystem::path(origin).stem().string();
    robot->SetAttribute("name", stem.empty() ? "robot" : stem.c_str());
  }
  struct Edge {
    std::string child, joint;
    int line = 0;
  };
  std::map<std::string, std::vector<Edge>> children;  // parent link -> its joints
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const auto* p = j->FirstChildElement("parent");
    const auto* c = j->FirstChildElement("child");
    const char* pn = p ? p->Attribute("link") : nullptr;
    const char* cn = c ? c->Attribute("link") : nullptr;
    const char* name = j->Attribute("name");
    if (pn && cn) children[pn].push_back({cn, name ? name : "", j->GetLineNum()});
  }
  // Depth-first from every link, without recursion: a joint to a link on the current path closes a loop.
  enum class Mark { kNew, kOnPath, kDone };
  std::map<std::string, Mark> mark;
  for (const auto& [start, unused] : children) {
    if (mark[start] != Mark::kNew) continue;
    std::vector<std::pair<std::string, std::size_t>> path{{start, 0}};
    mark[start] = Mark::kOnPath;
    while (!path.empty()) {
      auto& [link, next] = path.back();
      const auto it = children.find(link);
      if (it == children.end() || next >= it->second.size()) {
        mark[link] = Mark::kDone;
        path.pop_back();
        continue;
      }
      const Edge e = it->second[next++];
      Mark& m = mark[e.child];
      if (m == Mark::kOnPath) {
        throw FileError(origin, e.line, "joint " + e.joint,
                        "a loop: its child link '" + e.child + "' is already above it (" +
                            (e.child == link ? "its own parent" : "'" + link + "' hangs below '" + e.child + "'") +
                            "); a URDF is a tree");
      }
      if (m == Mark::kNew) {
        m = Mark::kOnPath;
        path.push_back({e.child, 0});
      }
    }
  }
  tinyxml2::XMLPrinter printer;
  robot->Accept(&printer);
  return std::string(printer.CStr(), static_cast<std::size_t>(std::max(printer.CStrSize() - 1, 0)));
}

/// What to give for a missing --base-link or --tip-link: the tree's root and the chains from it,
/// the links that end one with the count of moving joints on the way (the longest first, at most
/// kShown), e.g. "the root is 'world'; the chains from it end at 'tool0' (6 moving joints), ...".
std::string chains_of(const urdf::ModelInterface& model) {
  constexpr std::size_t kShown = 12;
  const auto root = model.getRoot();
  if (!root) return "the URDF has no root link";
  std::vector<std::pair<int, std::string>> leaves;
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> todo{{root, 0}};
  std::set<std::string> seen;
  while (!todo.empty()) {
    const auto [l, moving] = todo.back();
    todo.pop_back();
    if (!seen.insert(l->name).second) continue;
    if (l->child_links.empty() && moving > 0) leaves.emplace_back(moving, l->name);
    for (const auto& j : l->child_joints) {
      const auto c = model.getLink(j->child_link_name);
      if (c) todo.emplace_back(c, moving + (j->type == urdf::Joint::FIXED ? 0 : 1));
    }
  }
  std::sort(leaves.begin(), leaves.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
  std::string s = "the root is '" + root->name + "'";
  if (leaves.empty()) return s + "; no link below it is reached through a moving joint";
  s += "; the chains from it end at";
  for (std::size_t i = 0; i < std::min(leaves.size(), kShown); ++i) {
    s += (i ? ", '" : " '") + leaves[i].second + "' (" + std::to_string(leaves[i].first) + " moving joint" + (leaves[i].first == 1 ? "" : "s") + ")";
  }
  if (leaves.size() > kShown) s += " and " + std::to_string(leaves.size() - kShown) + " more";
  return s + " (a tip may also be a link inside a chain, a base any link above it)";
}

}  // namespace

RobotDescription parse_robot_urdf(const std::string& xml, const std::string& origin, const UrdfImportOptions& o) {
  const std::string checked = checked_robot_xml(xml, origin);
  urdf::ModelInterfaceSharedPtr model;
  std::string why;
  {
    Capture c;
    model = urdf::parseURDF(checked);
    why = c.text();
  }
  if (!model) {
    throw FileError(origin, 0, "", "not a URDF urdfdom accepts (a loop, a link with two parents, a joint naming a missing link, bad XML): " +
                                       (why.empty() ? std::string("no reason given") : why));
  }
  // A URDF with a loop makes urdfdom's links own each other (shared pointers in a cycle):
  // checked_robot_xml refuses one before urdfdom reads it; should one pass, break the tree's
  // links whatever happens below, or the model leaks.
  struct Untangle {
    urdf::ModelInterfaceSharedPtr m;
    ~Untangle() {
      for (auto& kv : m->links_) {
        kv.second->child_links.clear();
        kv.second->child_joints.clear();
        kv.second->parent_joint.reset();
      }
    }
  } untangle{model};
  if (o.base_link.empty() || o.tip_link.empty()) {
    const bool base = o.base_link.empty();
    throw FileError(origin, 0, base ? "--base-link" : "--tip-link",
                    std::string("missing: the link ") + (base ? "the robot's base frame is" : "the reflector is fixed to") + "; " + chains_of(*model));
  }
  const auto base = model->getLink(o.base_link), tip = model->getLink(o.tip_link);
  auto names = [&] {
    std::vector<urdf::LinkSharedPtr> links;
    model->getLinks(links);
    std::string s;
    for (const auto& l : links) s += (s.empty() ? "" : ", ") + l->name;
    return s;
  };
  if (!base) throw FileError(origin, 0, "--base-link", "no link '" + o.base_link + "' in the URDF (links: " + names() + ")");
  if (!tip) throw FileError(origin, 0, "--tip-link", "no link '" + o.tip_link + "' in the URDF (links: " + names() + ")");
  // From the tip up to the base.
  std::vector<urdf::JointSharedPtr> path;
  std::set<std::string> seen;
  for (urdf::LinkConstSharedPtr l = tip; l != base;) {
    if (!seen.insert(l->name).second) {
      throw FileError(origin, 0, "link " + l->name, "a loop: the chain up from tip link '" + o.tip_link + "' comes back to '" + l->name + "'");
    }
    if (!l->parent_joint) {
      throw FileError(origin, 0, "--tip-link",
                      "no path from base link '" + o.base_link + "' to tip link '" + o.tip_link + "': '" + o.tip_link +
                          "' is not below '" + o.base_link + "' (the chain up from it ends at the root '" + l->name + "')");
    }
    path.push_back(l->parent_joint);
    l = model->getLink(l->parent_joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());
  RobotDescription r;
  r.name = model->getName();
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  for (const auto& j : path) {
    if (j->mimic) {
      throw FileError(origin, 0, "joint " + j->name,
                      "a mimic joint (of '" + j->mimic->joint_name + "'): not supported (a joint driven by another); give it as its own joint");
    }
    const Eigen::Isometry3d T = pending * to_eigen(j->parent_to_joint_origin_transform);
    const auto child = model->getLink(j->child_link_name);
    // Its mass joins the link of the last moving joint (in that link's frame: T for a fixed link).
    const auto add_inertial = [&](const Eigen::Isometry3d& frame) {
      if (!child || !child->inertial || !(child->inertial->mass > 0) || r.joints.empty()) return;
      const auto& c = child->inertial->origin.position;
      const Vector3d p = frame * Vector3d(c.x, c.y, c.z);
      JointDescription& link = r.joints.back();
      const double m = link.mass_kg + child->inertial->mass;
      link.com_m = (link.mass_kg * link.com_m + child->inertial->mass * p) / m;
      link.mass_kg = m;
    };
    if (j->type == urdf::Joint::FIXED) {
      pending = T;
      add_inertial(T);
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS && j->type != urdf::Joint::PRISMATIC) {
      throw FileError(origin, 0, "joint " + j->name, "a " + type_name(j->type) + " joint: not a joint of a serial arm (revolute, continuous, prismatic, fixed)");
    }
    JointDescription d;
    d.name = j->name;
    d.type = j->type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    d.convention = Convention::kPlacement;
    d.placement = xyz_rpy(T);
    const Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
    if (!(axis.norm() > 1e-9)) throw FileError(origin, 0, "joint " + j->name, "zero axis");
    d.axis = axis.normalized();
    if (j->type == urdf::Joint::CONTINUOUS) {
      d.lower_rad = -o.continuous_limit_rad;
      d.upper_rad = o.continuous_limit_rad;
    } else {
      if (!j->limits) throw FileError(origin, 0, "joint " + j->name, "no <limit> (a " + type_name(j->type) + " joint needs its range)");
      d.lower_rad = j->limits->lower;
      d.upper_rad = j->limits->upper;
      if (d.lower_rad == 0 && d.upper_rad == 0) {
        // What an exporter writes for "no range given" (URDF's defaults are 0 and 0).
        throw FileError(origin, 0, "joint " + j->name,
                        "limits 0 and 0: an empty range (lower and upper absent or written as 0); give the joint's range in its "
                        "<limit lower=... upper=...>, or type=\"continuous\" for a joint that turns freely");
      }
      if (!(d.lower_rad < d.upper_rad)) throw FileError(origin, 0, "joint " + j->name, "limits reversed or empty: lower must be < upper");
    }
    d.gear_ratio = o.gear_ratio;
    r.joints.push_back(d);
    pending = Eigen::Isometry3d::Identity();
    add_inertial(Eigen::Isometry3d::Identity());
  }
  if (r.joints.empty()) throw FileError(origin, 0, "--tip-link", "no moving joint between '" + o.base_link + "' and '" + o.tip_link + "'");
  if (r.joints.size() > static_cast<std::size_t>(kMaxJoints)) {
    throw FileError(origin, 0, "", std::to_string(r.joints.size()) + " moving joints from base to tip: at most " + std::to_string(kMaxJoints));
  }
  r.reflector_in_flange_m = pending * o.reflector_in_tip_m;
  for (int j : o.compliance) {
    if (j < 1 || j > static_cast<int>(r.joints.size())) {
      throw FileError(origin, 0, "--compliance", std::to_string(j) + " is not a moving joint 1.." + std::to_string(r.joints.size()));
    }
    if (!r.compliance.empty() && j - 1 <= r.compliance.back()) throw FileError(origin, 0, "--compliance", "joint numbers must increase");
    r.compliance.push_back(j - 1);
  }
  r.reference_posture_rad = r.reference();
  try {
    (void)r.structure();
  } catch (const std::invalid_argument& e) {
    throw FileError(origin, 0, "", e.what());
  }
  return r;
}

RobotDescription load_robot_urdf(const std::string& path, const UrdfImportOptions& o) {
  return parse_robot_urdf(read_text_file(path, "URDF"), path, o);
}

}  // namespace pa10::io
