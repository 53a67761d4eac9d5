//! Serial chains from URDF (parsed by urdf-rs; the one place URDF is handled): the chain from the
//! root link to a named end link, with revolute, continuous, prismatic and fixed joints, `<mimic>`
//! joints that follow an independent joint of the chain, joint limits from the file (continuous
//! joints get `[−π, π]`) and an optional tool offset.
//!
//! Before urdf-rs reads the file it is checked and completed here: plain URDF with any namespace
//! declarations is accepted (xacro leaves `xmlns:xacro` in its output); real xacro content —
//! elements in the xacro namespace, `${…}` or `$(…)` substitutions — is refused; a `<limit>`
//! without `velocity` (which goalbabble does not use) is completed; files with more than
//! [`MAX_JOINTS`] joints, larger than [`MAX_URDF_BYTES`] or nested deeper than [`MAX_URDF_DEPTH`]
//! are refused before they are parsed.

use std::collections::HashMap;

use super::chain::{JointKind, JointSpec, Mimic, SerialChain, MAX_JOINTS};
use super::{BodyError, JointLimits};

/// The largest URDF file read (bytes).
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// The deepest element nesting read (URDF needs about 5 levels: robot, link, visual, geometry,
/// mesh); deeper files are refused before they are parsed, so that nothing recurses too deep.
pub const MAX_URDF_DEPTH: usize = 200;

/// The deepest nesting of elements in `text`, counted on the raw text (comments, CDATA,
/// declarations and self-closing elements do not nest); stops counting past `limit`.
/// The largest joint limit (and mimic factor) a URDF may give, in radians or metres: beyond it the
/// file is not of an arm (a wrong unit, a corrupt file) and learning could not sample it.
const MAX_LIMIT: f64 = 1e4;

fn nesting_depth(text: &str, limit: usize) -> usize {
    let b = text.as_bytes();
    let (mut i, mut depth, mut deepest) = (0, 0usize, 0usize);
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        i += k;
        let rest = &text[i..];
        let skip_to = |end: &str| rest.find(end).map_or(b.len(), |e| i + e + end.len());
        if rest.starts_with("<!--") {
            i = skip_to("-->");
        } else if rest.starts_with("<![CDATA[") {
            i = skip_to("]]>");
        } else if rest.starts_with("<?") || rest.starts_with("<!") {
            i = skip_to(">");
        } else if rest.starts_with("</") {
            depth = depth.saturating_sub(1);
            i = skip_to(">");
        } else {
            let end = rest.find('>').map_or(b.len(), |e| i + e);
            if end == b.len() || b[end - 1] != b'/' {
                depth += 1;
                deepest = deepest.max(depth);
                if deepest > limit {
                    return deepest;
                }
            }
            i = (end + 1).min(b.len());
        }
        if i >= b.len() {
            break;
        }
    }
    deepest
}

/// The message for xacro content, with what gave it away.
fn xacro(what: &str) -> String {
    format!("this is a xacro file ({what}): expand it to plain URDF first (e.g. `xacro robot.urdf.xacro > robot.urdf`)")
}

/// The first xacro construct in `e` or below it, described.
fn xacro_content(e: &xml::Element) -> Option<String> {
    if e.ns.as_deref().is_some_and(|ns| ns.contains("xacro")) {
        return Some(format!("it has a <xacro:{}> element", e.name));
    }
    for ((name, _), value) in &e.attributes {
        if value.contains("${") || value.contains("$(") {
            return Some(format!("<{} {name}=\"{value}\"> is a xacro substitution", e.name));
        }
    }
    e.children.iter().find_map(|c| match c {
        xml::Xml::ElementNode(child) => xacro_content(child),
        xml::Xml::CharacterNode(t) if t.contains("${") || t.contains("$(") => {
            Some(format!("the text {:?} is a xacro substitution", t.trim()))
        }
        _ => None,
    })
}

/// Completes every `<limit>` without `velocity` (urdf-rs requires it; goalbabble does not use it).
fn complete_limits(e: &mut xml::Element) {
    if e.name == "limit" && e.get_attribute("velocity", None).is_none() {
        e.set_attribute("velocity".into(), None, "0".into());
    }
    for c in &mut e.children {
        if let xml::Xml::ElementNode(child) = c {
            complete_limits(child);
        }
    }
}

/// Checks the text and returns it ready for urdf-rs.
fn prepare(text: &str, bad: &dyn Fn(String) -> BodyError) -> Result<String, BodyError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(bad(format!(
            "the file has {} bytes, at most {MAX_URDF_BYTES} are read",
            text.len()
        )));
    }
    let joints = text.matches("<joint").count();
    if joints > MAX_JOINTS {
        return Err(bad(format!(
            "the file has {joints} joints, at most {MAX_JOINTS} are supported"
        )));
    }
    let depth = nesting_depth(text, MAX_URDF_DEPTH);
    if depth > MAX_URDF_DEPTH {
        return Err(bad(format!(
            "elements are nested more than {MAX_URDF_DEPTH} deep (a URDF needs about 5 levels)"
        )));
    }
    let mut root: xml::Element = match text.parse() {
        Ok(e) => e,
        Err(_) if text.contains("<xacro:") => return Err(bad(xacro("it has <xacro:…> elements"))),
        Err(e) => return Err(bad(format!("not a valid URDF: {e}"))),
    };
    if let Some(what) = xacro_content(&root) {
        return Err(bad(xacro(&what)));
    }
    complete_limits(&mut root);
    Ok(format!("{root}"))
}

/// Builds the chain from the root of the URDF in `text` to `end_link`. `source` names the file in
/// messages.
pub fn chain_from_urdf(text: &str, source: &str, end_link: &str, tool: [f64; 3]) -> Result<SerialChain, BodyError> {
    // A `.xacro` name alone is no error (the content decides), but a hint when the content fails.
    chain(text, source, end_link, tool).map_err(|e| match e {
        BodyError::Invalid(m) if source.ends_with(".xacro") && !m.contains("xacro file") => BodyError::Invalid(format!(
            "{m} (its name ends in .xacro: if it is a xacro file, expand it to plain URDF first, e.g. `xacro robot.urdf.xacro > robot.urdf`)"
        )),
        e => e,
    })
}

/// The first `max` names joined by ", ", and how many more there are: a bounded list.
fn listed(names: &[&str], max: usize) -> String {
    let shown: Vec<String> = names.iter().take(max).map(|n| crate::echo::echo_max(n, 80)).collect();
    match names.len().saturating_sub(max) {
        0 => shown.join(", "),
        more => format!("{}, … and {more} more", shown.join(", ")),
    }
}

fn chain(text: &str, source: &str, end_link: &str, tool: [f64; 3]) -> Result<SerialChain, BodyError> {
    let bad = |msg: String| BodyError::Invalid(format!("{source}: {msg}"));
    let prepared = prepare(text, &bad)?;
    let robot = urdf_rs::read_from_string(&prepared).map_err(|e| bad(format!("not a valid URDF: {e}")))?;
    // Names are unique and the joints form a tree: otherwise a column, a command or the chain
    // would silently be another joint's.
    for (what, names) in [
        (
            "joint",
            robot.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(),
        ),
        ("link", robot.links.iter().map(|l| l.name.as_str()).collect()),
    ] {
        let mut seen = std::collections::HashSet::new();
        if let Some(twice) = names.iter().find(|n| !seen.insert(**n)) {
            return Err(bad(format!(
                "two {what}s are named {:?}; a URDF's {what} names are unique",
                crate::echo::echo_max(twice, 80)
            )));
        }
    }
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    for j in &robot.joints {
        if let Some(first) = parent_of.insert(j.child.link.as_str(), j.name.as_str()) {
            return Err(bad(format!(
                "link {:?} is the child of two joints ({:?} and {:?}); a URDF's joints form a tree",
                crate::echo::echo_max(&j.child.link, 80),
                crate::echo::echo_max(first, 80),
                crate::echo::echo_max(&j.name, 80)
            )));
        }
    }
    if !robot.links.iter().any(|l| l.name == end_link) {
        let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        return Err(bad(format!(
            "no link named {:?}; the links are: {}",
            crate::echo::echo_max(end_link, 80),
            listed(&names, 20)
        )));
    }
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let children: std::collections::HashSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !children.contains(l))
        .collect();
    // Walk up from the end link.
    let mut path = Vec::new();
    let mut link = end_link;
    while let Some(j) = by_child.get(link) {
        if path.len() > robot.joints.len() {
            return Err(bad("the joints form a cycle".into()));
        }
        path.push(*j);
        link = j.parent.link.as_str();
    }
    if roots.len() != 1 || roots[0] != link {
        return Err(bad(format!(
            "no path from the root link {} to {end_link:?} (the walk up from it ends at {link:?})",
            roots.first().map_or("(none)".to_string(), |r| format!("{r:?}"))
        )));
    }
    path.reverse();
    let mut specs = Vec::with_capacity(path.len());
    let (mut lo, mut hi) = (Vec::new(), Vec::new());
    for j in path {
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(bad(format!(
                    "joint {:?} is of type {other:?}; supported are revolute, continuous, prismatic and fixed",
                    j.name
                )))
            }
        };
        let mimic = match (&j.mimic, kind) {
            (Some(m), _)
                if [m.multiplier, m.offset]
                    .iter()
                    .flatten()
                    .any(|v| !v.is_finite() || v.abs() > MAX_LIMIT) =>
            {
                return Err(bad(format!(
                    "joint {:?} mimics {:?} with multiplier {} and offset {}; both are finite and within ±{MAX_LIMIT}",
                    j.name,
                    m.joint,
                    crate::echo::number(m.multiplier.unwrap_or(1.0)),
                    crate::echo::number(m.offset.unwrap_or(0.0))
                )))
            }
            (Some(m), k) if k != JointKind::Fixed => Some(Mimic {
                joint: m.joint.clone(),
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            }),
            _ => None,
        };
        if kind != JointKind::Fixed && mimic.is_none() {
            let (l, u) = if j.joint_type == urdf_rs::JointType::Continuous {
                (-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                (j.limit.lower, j.limit.upper)
            };
            if !(l.is_finite() && u.is_finite() && l < u) {
                return Err(bad(format!(
                    "joint {:?} ({:?}) needs finite limits with lower < upper, but has [{}, {}] (a missing <limit> reads as [0, 0])",
                    j.name,
                    j.joint_type,
                    crate::echo::number(l),
                    crate::echo::number(u)
                )));
            }
            if l.abs().max(u.abs()) > MAX_LIMIT {
                return Err(bad(format!(
                    "joint {:?} has the limits [{}, {}]; limits are within ±{MAX_LIMIT} (radians, or metres for a prismatic joint)",
                    j.name,
                    crate::echo::number(l),
                    crate::echo::number(u)
                )));
            }
            lo.push(l);
            hi.push(u);
        }
        specs.push(JointSpec {
            name: j.name.clone(),
            xyz: *j.origin.xyz,
            rpy: *j.origin.rpy,
            axis: *j.axis.xyz,
            kind,
            mimic,
        });
    }
    if lo.is_empty() {
        return Err(bad(format!("the chain to {end_link:?} has no moving joint")));
    }
    // (Their errors are `Invalid` already: keep the message, prefixed by the file once.)
    let inner = |e: BodyError| match e {
        BodyError::Invalid(m) => bad(m),
        other => bad(other.to_string()),
    };
    let limits = JointLimits::new(lo, hi).map_err(inner)?;
    SerialChain::new(&specs, limits, tool).map_err(inner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::chain::{baxter_left, baxter_left_joints};
    use crate::body::Kinematics;

    /// A hand-written test URDF: base → (fixed up 0.1) → shoulder (revolute z, ±2) → link 0.5 →
    /// elbow (revolute y) → link 0.4 → slide (prismatic x) → tip (fixed, 0.05 along x).
    const TEST: &str = r#"<?xml version="1.0"?>
<robot name="test">
  <link name="base"/><link name="torso"/><link name="upper"/><link name="fore"/><link name="slider"/><link name="tip"/>
  <link name="camera"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="slider"/><origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="tipj" type="fixed"><parent link="slider"/><child link="tip"/><origin xyz="0.05 0 0"/></joint>
  <joint name="cam" type="fixed"><parent link="torso"/><child link="camera"/><origin xyz="0 0 0.3"/></joint>
</robot>"#;

    #[test]
    fn chain_fk_matches_hand_computed_positions() {
        let c = chain_from_urdf(TEST, "test.urdf", "tip", [0.0; 3]).unwrap();
        assert_eq!(c.joint_names(), ["shoulder", "elbow", "slide"]);
        let mut x = [0.0; 3];
        let at = |q: [f64; 3], x: &mut [f64; 3]| c.fk(&q, x).unwrap();
        at([0.0, 0.0, 0.0], &mut x);
        assert!(
            (x[0] - 0.95).abs() < 1e-9 && x[1].abs() < 1e-9 && (x[2] - 0.1).abs() < 1e-9,
            "{x:?}"
        );
        // Shoulder π/2: everything swings to +y.
        at([std::f64::consts::FRAC_PI_2, 0.0, 0.1], &mut x);
        assert!(
            x[0].abs() < 1e-9 && (x[1] - 1.05).abs() < 1e-9 && (x[2] - 0.1).abs() < 1e-9,
            "{x:?}"
        );
        // Elbow about y by θ: the forearm (0.4 + d + 0.05) tilts down: x = 0.5 + L cos θ, z = 0.1 − L sin θ.
        let (th, d) = (0.6f64, 0.15);
        at([0.0, th, d], &mut x);
        let l = 0.4 + d + 0.05;
        assert!(
            (x[0] - (0.5 + l * th.cos())).abs() < 1e-9
                && x[1].abs() < 1e-9
                && (x[2] - (0.1 - l * th.sin())).abs() < 1e-9,
            "{x:?}"
        );
        // A tool offset in the end link's frame.
        let t = chain_from_urdf(TEST, "test.urdf", "tip", [0.0, 0.0, 0.2]).unwrap();
        t.fk(&[0.0, 0.0, 0.0], &mut x).unwrap();
        assert!((x[0] - 0.95).abs() < 1e-9 && (x[2] - 0.3).abs() < 1e-9, "{x:?}");
        assert_eq!(c.limits().max(), &[2.0, 2.0, 0.2]);
    }

    /// The built-in Baxter as URDF text, from the same table.
    fn baxter_urdf() -> String {
        let (joints, limits) = baxter_left_joints();
        let mut s = String::from("<robot name=\"baxter\">\n<link name=\"base\"/>\n");
        let mut parent = "base".to_string();
        let mut k = 0;
        for j in &joints {
            let child = if j.name == "left_hand" {
                "left_hand".to_string()
            } else {
                format!("{}_link", j.name)
            };
            s.push_str(&format!("<link name=\"{child}\"/>\n"));
            let (ty, lim) = match j.kind {
                JointKind::Fixed => ("fixed", String::new()),
                _ => {
                    let l = format!(
                        "<limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/>",
                        limits.min()[k],
                        limits.max()[k]
                    );
                    k += 1;
                    ("revolute", l)
                }
            };
            s.push_str(&format!(
                "<joint name=\"{}\" type=\"{ty}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"0 0 1\"/>{lim}</joint>\n",
                j.name, j.xyz[0], j.xyz[1], j.xyz[2], j.rpy[0], j.rpy[1], j.rpy[2]
            ));
            parent = child;
        }
        s.push_str("</robot>\n");
        s
    }

    #[test]
    fn the_built_in_baxter_matches_its_urdf() {
        let from_file = chain_from_urdf(&baxter_urdf(), "baxter.urdf", "left_hand", [0.0; 3]).unwrap();
        let built_in = baxter_left();
        assert_eq!(from_file.limits(), built_in.limits());
        let mut rng = crate::rng::stream(3, 0, crate::rng::Stream::Targets);
        use rand::Rng as _;
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        for _ in 0..100 {
            let q: Vec<f64> = (0..7)
                .map(|j| rng.random_range(built_in.limits().min()[j]..built_in.limits().max()[j]))
                .collect();
            from_file.fk(&q, &mut a).unwrap();
            built_in.fk(&q, &mut b).unwrap();
            for i in 0..3 {
                assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn huge_numbers_in_a_urdf_are_refused_with_the_joint_and_the_number() {
        let e = |from: &str, to: &str| {
            let text = TEST.replacen(from, to, 1);
            assert_ne!(text, TEST, "{from}");
            chain_from_urdf(&text, "r.urdf", "tip", [0.0; 3])
                .unwrap_err()
                .to_string()
        };
        let origin = e(r#"<origin xyz="0.5 0 0"/>"#, r#"<origin xyz="1e308 0 0"/>"#);
        assert!(origin.contains("joint elbow: its origin is 1e308 m away"), "{origin}");
        let limit = e(r#"lower="-2" upper="2""#, r#"lower="-1e308" upper="1e308""#);
        assert!(
            limit.contains("\"shoulder\" has the limits [-1e308, 1e308]; limits are within ±10000"),
            "{limit}"
        );
        // A huge axis is a direction like any other.
        let text = TEST.replacen(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1e308 1e308"/>"#, 1);
        let c = chain_from_urdf(&text, "r.urdf", "tip", [0.0; 3]).unwrap();
        let mut x = [0.0; 3];
        c.fk(&[0.3, 0.5, 0.1], &mut x).unwrap();
        assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
    }

    #[test]
    fn every_error_case_has_its_message() {
        let e = |text: &str, end: &str| chain_from_urdf(text, "r.urdf", end, [0.0; 3]).unwrap_err().to_string();
        assert!(e(TEST, "hand")
            .contains("no link named \"hand\"; the links are: base, torso, upper, fore, slider, tip, camera"));
        let floating = TEST.replace("type=\"prismatic\"", "type=\"floating\"");
        assert!(e(&floating, "tip")
            .contains("joint \"slide\" is of type Floating; supported are revolute, continuous, prismatic and fixed"));
        let unlimited = TEST.replace(
            "<limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/></joint>\n  <joint name=\"slide\"",
            "</joint>\n  <joint name=\"slide\"",
        );
        assert!(
            e(&unlimited, "tip").contains("joint \"elbow\" (Revolute) needs finite limits"),
            "{}",
            e(&unlimited, "tip")
        );
        let continuous = unlimited.replace("name=\"elbow\" type=\"revolute\"", "name=\"elbow\" type=\"continuous\"");
        assert!(chain_from_urdf(&continuous, "r.urdf", "tip", [0.0; 3]).is_ok());
        assert!(e("<robot name=\"x\"><link name=\"a\"></robot>", "a").contains("not a valid URDF"));
        // Names are unique and a link has one parent.
        let twice = TEST.replace("name=\"slide\"", "name=\"elbow\"");
        assert!(e(&twice, "tip").contains("two joints are named \"elbow\"; a URDF's joint names are unique"));
        let two_links = TEST.replace("<link name=\"camera\"/>", "<link name=\"camera\"/><link name=\"tip\"/>");
        assert!(e(&two_links, "tip").contains("two links are named \"tip\""));
        // A list of names in a message is bounded: the first 20 and how many more.
        let many: String = (0..500).map(|i| format!("<link name=\"extra{i}\"/>")).collect();
        let big = TEST.replace("<link name=\"camera\"/>", &format!("<link name=\"camera\"/>{many}"));
        let msg = e(&big, "nowhere");
        assert!(msg.contains("… and 487 more") && msg.len() < 1000, "{msg}");
        assert!(e("<robot name=\"x\"", "a").contains("not a valid URDF"));
        let two_roots = TEST.replace(
            "<link name=\"camera\"/>",
            "<link name=\"camera\"/><link name=\"island\"/>",
        );
        assert!(e(&two_roots, "tip").contains("no path from the root link"));
        assert!(e(
            "<robot xmlns:xacro=\"http://ros.org/wiki/xacro\"><xacro:macro name=\"m\"/></robot>",
            "a"
        )
        .contains("this is a xacro file (it has a <xacro:macro> element): expand it to plain URDF first"));
        // A plain URDF named .xacro is read; a broken one gets the hint.
        assert!(chain_from_urdf(TEST, "arm.urdf.xacro", "tip", [0.0; 3]).is_ok());
        assert!(e("<robot name=\"x\"", "a").contains("not a valid URDF"));
        let broken = chain_from_urdf("<robot", "arm.urdf.xacro", "tip", [0.0; 3])
            .unwrap_err()
            .to_string();
        assert!(
            broken.contains("its name ends in .xacro: if it is a xacro file, expand it"),
            "{broken}"
        );
        // Nesting far deeper than URDF's is refused before anything recurses.
        let deep = format!(
            "<robot name=\"r\">{}{}</robot>",
            "<a>".repeat(100_000),
            "</a>".repeat(100_000)
        );
        assert!(e(&deep, "a").contains("nested more than 200 deep"), "{}", e(&deep, "a"));
        assert_eq!(nesting_depth(TEST, 200), 2);
        assert_eq!(
            nesting_depth("<a><!-- <b><c> --><![CDATA[<d>]]><?x <e>?><f/></a>", 200),
            1
        );
    }
}
