//! `perigrain preview`: a study's damage field (16-bit grey + alpha, blank in a viewer) becomes an
//! 8-bit RGB picture whose damage and fragment panels are coloured exactly where the particle's
//! nodes are; the pictures `perigrain run` writes keep their field at the top left, pixel for
//! pixel, with the legend beside and below it.

mod common;

use std::process::{Command, Output};

use image::{Rgb, RgbImage};
use perigrain::output::{self, FILE_ACROSS, Raster, SIDE_GAP, TITLE_BAND};
use perigrain::study::TestKey;
use perigrain::study::damage::DamageField;
use perigrain::study::runner::{damage_path, read_folder_study};

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);

fn perigrain(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every pixel of the `raster`-sized box at `(x0, y0)` of `img` is coloured (not white) exactly
/// where the raster shows a node; returns the coloured pixels.
fn coloured_where_the_nodes_are(img: &RgbImage, raster: &Raster, (x0, y0): (u32, u32)) -> usize {
    let mut coloured = 0;
    for y in 0..raster.height {
        for x in 0..raster.width {
            let p = *img.get_pixel(x0 + x, y0 + y);
            let node = raster.node(x, y).is_some();
            assert_eq!(
                p != WHITE,
                node,
                "pixel ({x}, {y}) of the box at ({x0}, {y0})"
            );
            coloured += usize::from(node);
        }
    }
    coloured
}

#[test]
fn a_study_field_previews_as_rgb_with_the_particle_where_its_nodes_are() {
    let dir = common::temp_dir("preview");
    let study = dir.join("study");
    ok(&perigrain(&[
        "study",
        "tests/scenes/ok/study_tiny.ron",
        "--out",
        study.to_str().unwrap(),
        "--threads",
        "2",
    ]));
    let key = TestKey::Sample {
        point: 1,
        sample: 2,
    };
    let field_png = study.join(damage_path(key));
    let out = dir.join("p1s2.png");
    let o = perigrain(&[
        "preview",
        study.to_str().unwrap(),
        "--point",
        "1",
        "--sample",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("preview"));
    // The crack pattern of the field: the tiny study's disks split from plate to plate.
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("crack pattern     plate to plate"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    let decoded = image::open(&out).unwrap();
    assert_eq!(decoded.color(), image::ColorType::Rgb8);
    let img = decoded.into_rgb8();
    let plan = read_folder_study(&study).unwrap().plan().unwrap();
    let scene = plan.scene(key);
    let field = DamageField::read_png(&field_png, scene.body.lattice()).unwrap();
    let raster = Raster::new(&field.lattice, FILE_ACROSS, 2);
    let left = output::damage_figure(&field.lattice, &field.damage(), None).width();
    let nodes = field.broken.len();
    // The damage panel, then the fragments panel (where the flood fill finds only fragments and
    // crack nodes, every node is coloured, black included).
    let a = coloured_where_the_nodes_are(&img, &raster, (0, TITLE_BAND));
    let b = coloured_where_the_nodes_are(&img, &raster, (left + SIDE_GAP, TITLE_BAND));
    assert_eq!(a, b);
    assert!(a >= nodes, "{a} coloured pixels for {nodes} nodes");
    // The damage panel is in the colour map's colours: some node is broken, so the picture is
    // not all intact-black.
    assert!(field.broken.iter().any(|&b| b > 0));
    let intact = output::damage_colour(0.0);
    assert!(
        (0..raster.height).any(|y| (0..raster.width).any(|x| {
            raster.node(x, y).is_some() && *img.get_pixel(x, y + TITLE_BAND) != intact
        }))
    );
    // The colour bar: the map's top colour (damage 1) to the right of the field.
    let top = output::damage_colour(1.0);
    assert!(
        (raster.width..left)
            .any(|x| (TITLE_BAND..TITLE_BAND + 60).any(|y| *img.get_pixel(x, y) == top)),
        "no colour bar"
    );

    // The field given as a file of the study's folder: the same picture, in DIR/preview/.
    ok(&perigrain(&["preview", field_png.to_str().unwrap()]));
    let default = study.join("preview").join(field_png.file_name().unwrap());
    assert_eq!(image::open(&default).unwrap().into_rgb8(), img);

    // Outside a study folder the lattice must be given.
    let loose = dir.join("loose.png");
    std::fs::copy(&field_png, &loose).unwrap();
    let o = perigrain(&["preview", loose.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--lattice"));
    ok(&perigrain(&[
        "preview",
        loose.to_str().unwrap(),
        "--lattice",
        "square",
    ]));
    assert!(dir.join("loose_preview.png").exists());

    // An RGB picture is not a damage field; a test the study lacks is named as such.
    let o = perigrain(&["preview", out.to_str().unwrap(), "--lattice", "square"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a study's damage field"));
    let o = perigrain(&[
        "preview",
        study.to_str().unwrap(),
        "--point",
        "9",
        "--sample",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("points 0 to 2"));
    let o = perigrain(&["preview", dir.join("absent.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such file"));
}

#[test]
fn the_run_pictures_keep_their_field_at_the_top_left_with_a_legend() {
    let dir = common::temp_dir("run-pictures");
    let scene = common::ok_scene("small_defective.ron");
    let mut sim = perigrain::sim::Sim::from_scene(&scene).unwrap();
    sim.run();
    let r = sim.results();
    let lattice = {
        let mut q = sim.world.query::<&perigrain::prelude::Lattice>();
        q.iter(&sim.world).next().unwrap().clone()
    };
    let path = dir.join("damage.png");
    output::write_damage_png(&path, &lattice, &r.damage).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    let raster = Raster::new(&lattice, FILE_ACROSS, 2);
    for y in 0..raster.height {
        for x in 0..raster.width {
            let want = raster
                .node(x, y)
                .map_or(WHITE, |n| output::damage_colour(r.damage[n]));
            assert_eq!(*img.get_pixel(x, y), want, "pixel ({x}, {y})");
        }
    }
    // The colour bar to the right, the scale bar below.
    assert!(img.width() > raster.width && img.height() > raster.height);
    let black_below = (0..img.width())
        .filter(|&x| *img.get_pixel(x, raster.height + 12) == Rgb([0, 0, 0]))
        .count();
    assert!(black_below > 20, "no scale bar: {black_below} black pixels");

    let path = dir.join("fragments.png");
    output::write_fragments_png(&path, &lattice, &r.fragments, 0.3).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    let colours = output::fragment_colours(&r.fragments);
    for y in 0..raster.height {
        for x in 0..raster.width {
            let want = raster.node(x, y).map_or(WHITE, |n| colours[n]);
            assert_eq!(*img.get_pixel(x, y), want, "pixel ({x}, {y})");
        }
    }
}
