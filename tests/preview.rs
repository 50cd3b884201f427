//! `perigrain preview`: a study's damage field (16-bit grey + alpha, blank in a viewer) becomes an
//! 8-bit RGB picture whose damage and fragment panels are coloured exactly where the particle's
//! nodes are, between the Brazilian plates where they stood at the peak; the pictures `perigrain run` writes keep their field pixel for pixel, the loading
//! plates drawn above and below it, the legend beside and below.

mod common;

use std::process::{Command, Output};

use image::{Rgb, RgbImage};
use perigrain::components::Lattice;
use perigrain::output::{self, FILE_ACROSS, PLATE_BAND, PlateBand, Raster, SIDE_GAP, TITLE_BAND};
use perigrain::sim::Sim;
use perigrain::study::TestKey;
use perigrain::study::damage::DamageField;
use perigrain::study::runner::{damage_path, read_folder_study};
use perigrain::study::table;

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

/// Every pixel of the `raster`-sized box at `(x0, y0)` of `img` is coloured (neither white nor
/// the plates' grey, which neither colour map holds) exactly where the raster shows a node;
/// returns the coloured pixels.
fn coloured_where_the_nodes_are(img: &RgbImage, raster: &Raster, (x0, y0): (u32, u32)) -> usize {
    let mut coloured = 0;
    for y in 0..raster.height {
        for x in 0..raster.width {
            let p = *img.get_pixel(x0 + x, y0 + y);
            let node = raster.node(x, y).is_some();
            assert_eq!(
                p != WHITE && p != output::PLATE_GREY,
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
    let mut field = DamageField::read_png(&field_png, scene.body.lattice()).unwrap();
    let sim = Sim::from_scene(&scene).unwrap();
    // The PNG numbers its cells from its corner; the plates stand against the body's own grid.
    let body = sim.world.get::<Lattice>(sim.body_entity()).unwrap();
    assert_eq!(body.cell.len(), field.lattice.cell.len());
    field.lattice = body.clone();
    let raster = Raster::new(&field.lattice, FILE_ACROSS, 2);
    // The Brazilian plates where they stood at the test's peak force: where the test's scene
    // spawns them, each moved in by half the closing its row records at the peak.
    let rows = table::read_rows(&study.join(table::TESTS_CSV))
        .unwrap()
        .rows;
    let row = rows.iter().find(|r| r.key() == key).unwrap();
    assert!(row.peak_displacement > 0.0);
    let mut plates = sim.plates();
    assert_eq!(plates.len(), 2);
    for p in &mut plates {
        p.point += p.normal * 0.5 * row.peak_displacement;
    }
    let left = output::damage_figure(&field.lattice, &field.damage(), None, &plates).width();
    let (x0, y0) = output::field_at(&raster, &plates);
    assert!(y0 > 0, "no plate band above the field");
    // Plate grey right above the disk's top pole and right below its bottom one, in both panels.
    let mid = x0 + raster.width / 2;
    for x in [mid, left + SIDE_GAP + mid] {
        assert_eq!(*img.get_pixel(x, TITLE_BAND + y0 - 1), output::PLATE_GREY);
        assert_eq!(
            *img.get_pixel(x, TITLE_BAND + y0 + raster.height),
            output::PLATE_GREY
        );
    }
    let nodes = field.broken.len();
    // The damage panel, then the fragments panel (where the flood fill finds only fragments and
    // crack nodes, every node is coloured, black included).
    let a = coloured_where_the_nodes_are(&img, &raster, (x0, TITLE_BAND + y0));
    let b = coloured_where_the_nodes_are(&img, &raster, (left + SIDE_GAP + x0, TITLE_BAND + y0));
    assert_eq!(a, b);
    assert!(a >= nodes, "{a} coloured pixels for {nodes} nodes");
    // The damage panel is in the colour map's colours: some node is broken, so the picture is
    // not all intact-black.
    assert!(field.broken.iter().any(|&b| b > 0));
    let intact = output::damage_colour(0.0);
    assert!((0..raster.height).any(|y| (0..raster.width).any(|x| {
        raster.node(x, y).is_some() && *img.get_pixel(x0 + x, y + y0 + TITLE_BAND) != intact
    })));
    // The colour bar: the map's top colour (damage 1) to the right of the field.
    let top = output::damage_colour(1.0);
    assert!(
        (x0 + raster.width..left)
            .any(|x| (TITLE_BAND..TITLE_BAND + y0 + 60).any(|y| *img.get_pixel(x, y) == top)),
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

/// The run of plate-grey pixels in column `x` of `img`, from row `y` on by steps of `dy`
/// (−1: upwards), and the row where it stops (`None`: at the picture's edge).
fn grey_run(img: &RgbImage, x: u32, y: u32, dy: i32) -> (u32, Option<u32>) {
    let mut n = 0;
    let mut at = i64::from(y);
    while (0..i64::from(img.height())).contains(&at) {
        if *img.get_pixel(x, at as u32) != output::PLATE_GREY {
            return (n, Some(at as u32));
        }
        n += 1;
        at += i64::from(dy);
    }
    (n, None)
}

#[test]
fn the_run_pictures_show_their_field_pixel_for_pixel_between_the_plates() {
    let dir = common::temp_dir("run-pictures");
    let scene = common::ok_scene("small_defective.ron");
    let mut sim = perigrain::sim::Sim::from_scene(&scene).unwrap();
    sim.run();
    let r = sim.results();
    let lattice = {
        let mut q = sim.world.query::<&perigrain::prelude::Lattice>();
        q.iter(&sim.world).next().unwrap().clone()
    };
    // The Brazilian test's two plates, the top one (normal downwards) first.
    let mut plates = sim.plates();
    plates.sort_by(|a, b| a.normal.y.total_cmp(&b.normal.y));
    assert_eq!(plates.len(), 2);
    let raster = Raster::new(&lattice, FILE_ACROSS, 2);
    let bands: Vec<PlateBand> = plates.iter().map(|p| PlateBand::new(&raster, p)).collect();
    let px_per_m = raster.px_per_spacing / lattice.spacing;
    // Each plate started touching the disk's contact surface, which on the square grid is the
    // edge of the field's box, and has pressed in by its travel (pixels; the run goes past the
    // peak, crushing under the plates), less than a band: the top band reaches that much less
    // above the field's box, so the field sits that much higher than a band below the top.
    let pressed: Vec<f64> = plates.iter().map(|p| p.travel() * px_per_m).collect();
    for &t in &pressed {
        assert!(t > 0.0 && t < PLATE_BAND - 1.0, "{t} pixels");
    }
    let (x0, y0) = output::field_at(&raster, &plates);
    assert_eq!((x0, y0), (0, (PLATE_BAND - pressed[0]).ceil() as u32));

    let path = dir.join("damage.png");
    output::write_damage_png(&path, &lattice, &r.damage, &plates).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    // The field pixel for pixel below the top plate's band; around the disk white, or grey
    // where a band reaches into the field's box.
    let background = |x: u32, y: u32| {
        let q = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        if bands.iter().any(|b| b.covers(q)) {
            output::PLATE_GREY
        } else {
            WHITE
        }
    };
    for y in 0..raster.height {
        for x in 0..raster.width {
            let want = raster
                .node(x, y)
                .map_or_else(|| background(x, y), |n| output::damage_colour(r.damage[n]));
            assert_eq!(*img.get_pixel(x0 + x, y0 + y), want, "pixel ({x}, {y})");
        }
    }
    // The plates: a grey band right above the top pole and right below the bottom one (each
    // plate touched the disk at the start and has only pressed in since, so no gap), as thick
    // as PLATE_BAND less what the plate pressed into the pole's nodes (they stay in view),
    // within a pixel's rounding.
    let x = raster.width / 2;
    let column: Vec<u32> = (0..raster.height)
        .filter(|&y| raster.node(x, y).is_some())
        .collect();
    let (pole_top, pole_bottom) = (column[0], *column.last().unwrap());
    let thick = |run: u32, pressed: f64| (f64::from(run) - (PLATE_BAND - pressed)).abs() <= 1.0;
    let (above, stop) = grey_run(&img, x, y0 + pole_top - 1, -1);
    assert!(
        thick(above, pressed[0]),
        "{above} grey pixels above the top pole"
    );
    assert!(stop.is_none_or(|y| *img.get_pixel(x, y) == WHITE));
    let (below, stop) = grey_run(&img, x, y0 + pole_bottom + 1, 1);
    assert!(
        thick(below, pressed[1]),
        "{below} grey pixels below the bottom pole"
    );
    // Beyond the bottom plate's band, the legend's white (its scale bar and text are further
    // left and lower).
    let beyond = stop.expect("the legend below the band");
    assert_eq!(*img.get_pixel(x, beyond), WHITE);
    assert!(beyond <= y0 + raster.height + PLATE_BAND as u32);
    // The bands run across the disk's width: grey at both ends of the top band's middle row
    // above the field's box.
    let mid = y0 / 2;
    for x in [1, raster.width - 2] {
        assert_eq!(*img.get_pixel(x, mid), output::PLATE_GREY, "({x}, {mid})");
    }
    // The colour bar to the right, the scale bar below the bottom plate.
    assert!(img.width() > raster.width && img.height() > beyond);
    let black_below = (0..img.width())
        .filter(|&x| *img.get_pixel(x, beyond + 12) == Rgb([0, 0, 0]))
        .count();
    assert!(black_below > 20, "no scale bar: {black_below} black pixels");

    let path = dir.join("fragments.png");
    output::write_fragments_png(&path, &lattice, &r.fragments, 0.3, &plates).unwrap();
    let img = image::open(&path).unwrap().into_rgb8();
    let colours = output::fragment_colours(&r.fragments);
    for y in 0..raster.height {
        for x in 0..raster.width {
            let want = raster
                .node(x, y)
                .map_or_else(|| background(x, y), |n| colours[n]);
            assert_eq!(*img.get_pixel(x0 + x, y0 + y), want, "pixel ({x}, {y})");
        }
    }
    let (above, _) = grey_run(&img, x, y0 + pole_top - 1, -1);
    assert!(
        thick(above, pressed[0]),
        "{above} grey pixels above the top pole"
    );
}
