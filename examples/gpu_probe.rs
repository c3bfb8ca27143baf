//! Probe: which f64 builtins naga/lavapipe accept.
use wgpu::util::DeviceExt;
fn main() {
    let mut d = wgpu::InstanceDescriptor::new_without_display_handle();
    d.backends = wgpu::Backends::VULKAN;
    let inst = wgpu::Instance::new(d);
    let ad = pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .expect("adapter");
    println!(
        "{:?} f64 {}",
        ad.get_info(),
        ad.features().contains(wgpu::Features::SHADER_F64)
    );
    let l = ad.limits();
    println!("storage/stage {} bind groups {} bindings/group {} max buffer {} max binding {} wg x {} inv {}", l.max_storage_buffers_per_shader_stage, l.max_bind_groups, l.max_bindings_per_bind_group, l.max_buffer_size, l.max_storage_buffer_binding_size, l.max_compute_workgroup_size_x, l.max_compute_invocations_per_workgroup);
    let (dev, q) = pollster::block_on(ad.request_device(&wgpu::DeviceDescriptor {
        label: None,
        required_features: wgpu::Features::SHADER_F64,
        required_limits: wgpu::Limits::default(),
        ..Default::default()
    }))
    .unwrap();
    for body in [
        "o[0] = o[0] * real(0.5);",
        "o[0] = o[0] * f64(0.5) + real(1e-3);",
        "o[0] = sqrt(o[0]);",
        "o[0] = abs(o[0]);",
        "o[0] = floor(o[0]);",
        "o[0] = fma(o[0], o[0], 1.0lf);",
        "o[0] = ldexp(o[0], 3);",
        "o[0] = pow(o[0], 2.0lf);",
        "o[0] = exp(o[0]);",
        "o[0] = log(o[0]);",
        "o[0] = f64(log(f32(o[0])));",
        "o[0] = round(o[0]);",
        "let e = frexp(o[0]); o[0] = e.fract;",
        "o[0] = max(o[0], 1.0lf);",
        "o[0] = sign(o[0]);",
    ] {
        let src = format!("alias real = f64;\n@group(0) @binding(0) var<storage, read_write> o: array<f64>;\n@compute @workgroup_size(1) fn main() {{ {body} }}");
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let m = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let p = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: None,
            layout: None,
            module: &m,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let err = pollster::block_on(scope.pop());
        if let Some(e) = err {
            println!(
                "FAIL {body}: {}",
                e.to_string()
                    .lines()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
            continue;
        }
        let buf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&[2.5f64]),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
        let rb = dev.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: 8,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &p.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buf.as_entire_binding(),
            }],
        });
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&p);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        enc.copy_buffer_to_buffer(&buf, 0, &rb, 0, 8);
        q.submit([enc.finish()]);
        rb.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        dev.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        let v: f64 = bytemuck::cast_slice::<u8, f64>(&rb.slice(..).get_mapped_range().unwrap())[0];
        println!("ok   {body} -> {v:.17}");
    }
}
