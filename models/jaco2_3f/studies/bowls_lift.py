"""Why the bowls are never lifted (models/jaco2_3f/README.md, "Bowls").

Replays saved states of the paper run's bowl attempts in the Python `mujoco` package (the same
MuJoCo 3.17 and the scene `graspx scene` writes) and continues each through the grasp and a full
3 s lift with the wrist limit switched off, to see whether the limit is what stops them:

    python3 bowls_lift.py results/paper/episodes.parquet target/release/graspx

Also prints, for the normal and rotated orientations of every shape, how far the lowest distal
fingertip sits below the object's top at the saved moment. Needs mujoco==3.17.0, pyarrow, pandas.
"""
import subprocess, sys
import mujoco, numpy as np, pandas as pd, pyarrow.parquet as pq

episodes, graspx = sys.argv[1], sys.argv[2]

t = pq.read_table(episodes, columns=['shape', 'orientation', 'object_size', 'closed.link_tips']).to_pandas()
tips = np.stack(t['closed.link_tips'].values).reshape(-1, 3, 2, 3)
t['lowest_tip_below_top'] = np.stack(t.object_size.values)[:, 2] - tips[:, :, 1, 2].min(1)
side = t[t.orientation != 'top_down']
print('median depth (m) of the lowest distal fingertip below the object top, saved moment')
print(side.groupby(['shape', 'orientation']).lowest_tip_below_top.median().round(3).unstack().to_string())

cols = ['shape', 'size', 'orientation', 'finger_speed', 'start_palm_pos', 'start_palm_mat',
        'closed.qpos', 'closed.qvel']
bowls = pq.read_table(episodes, columns=cols,
                      filters=[('shape', 'in', ['rectangular_bowl', 'rounded_bowl'])]).to_pandas()
sample = pd.concat([g.sample(40, random_state=2) for _, g in bowls.groupby(['shape', 'orientation'])])
scenes, rows = {}, []
for _, row in sample.iterrows():
    key = (row['shape'], row['size'], row['orientation'])
    if key not in scenes:
        xml = subprocess.run([graspx, 'scene', '--shape', key[0], '--size', key[1], '--orientation', key[2]],
                             capture_output=True, text=True, check=True).stdout
        scenes[key] = mujoco.MjModel.from_xml_string(xml)
    m = scenes[key]
    d = mujoco.MjData(m)
    m.body_pos[m.body('hand').id] = np.array(row['start_palm_pos'])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.array(row['start_palm_mat'], dtype=float))
    m.body_quat[m.body('palm').id] = quat
    d.qpos[:] = np.array(row['closed.qpos'])
    d.qvel[:] = np.array(row['closed.qvel'])
    for i, name in enumerate(['f1', 'f2', 'f3']):
        d.ctrl[m.actuator(name).id] = row['finger_speed'][i]
    for _ in range(int(6.04 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    for name in ['f1', 'f2', 'f3']:
        d.ctrl[m.actuator(name).id] = 0.05
    d.ctrl[m.actuator('hand_slide_z').id] = 0.15
    peak = 0.0
    for _ in range(int(3.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        peak = max(peak, d.body('object').xpos[2])
    rows.append((key[0], key[2], peak))
r = pd.DataFrame(rows, columns=['shape', 'orientation', 'peak'])
r['above_8cm'] = r.peak > 0.08
r['success_height'] = r.peak >= 0.195
print('\nbowls replayed from the saved state, full 3 s lift without the wrist limit (40 per row)')
print(r.groupby(['shape', 'orientation'])[['above_8cm', 'success_height']].sum().to_string())
