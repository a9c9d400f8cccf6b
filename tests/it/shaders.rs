//! The WGSL shaders parse and validate with naga (the shader compiler wgpu itself
//! uses, same version), without any GPU adapter: a broken shader fails here on every
//! machine, not only where an adapter happens to exist.

fn validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    module
}

fn entry_points(m: &naga::Module) -> Vec<String> {
    m.entry_points.iter().map(|e| e.name.clone()).collect()
}

#[test]
fn every_shader_validates_and_has_the_entry_points_the_pipelines_name() {
    let shapes = validate("shapes.wgsl", include_str!("../../shaders/shapes.wgsl"));
    let text = validate("text.wgsl", include_str!("../../shaders/text.wgsl"));
    let have = entry_points(&shapes);
    for kind in formation_sim::render::primitives::Kind::ALL {
        let (vs, fs) = kind.entry_points();
        for e in [vs, fs] {
            assert!(
                have.iter().any(|h| h == e),
                "shapes.wgsl lacks {e} ({kind:?})"
            );
        }
    }
    let have = entry_points(&text);
    for e in ["vs_main", "fs_main"] {
        assert!(have.iter().any(|h| h == e), "text.wgsl lacks {e}");
    }
}
