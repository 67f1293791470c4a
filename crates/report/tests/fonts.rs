//! The PNG figures draw their text with the font the crate carries, whatever
//! fonts the machine has.

use formation::run::run;
use formation::scenario::Scenario;

/// Pixels darker than mid-grey in rows `rows` of the PNG at `path`.
fn dark_pixels(path: &std::path::Path, rows: std::ops::Range<u32>) -> usize {
    let image = image::open(path).unwrap().to_luma8();
    rows.flat_map(|y| (0..image.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[0] < 128)
        .count()
}

#[test]
fn png_figures_draw_their_title_with_the_carried_font() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
    let mut scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap();
    scenario.horizon = 1.0;
    let r = run(&scenario).unwrap();
    let dir = std::env::temp_dir().join(format!("report-fonts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("paths.png");
    // Without a font plotters cannot measure the caption, and drawing fails here.
    report::figures::paths(&r, &png).unwrap();
    // The caption is the only thing above the chart (16 px margin, 22 px text, the
    // plot's frame from about row 45 down): its glyphs are the dark pixels there.
    let title = dark_pixels(&png, 0..40);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(title > 150, "only {title} dark pixels where the title is");
}
