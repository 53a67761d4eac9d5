"""explauto 1.4.0 on its own 50-joint arm ("high_dimensional"), random goals, N samples (default
10 000); evaluated open-loop and noise-free on goalbabble's explauto50 test targets. Run by run.sh."""
import collections, collections.abc, csv, sys, time
collections.MutableMapping = collections.abc.MutableMapping
import numpy as np
from explauto import Environment, SensorimotorModel, InterestModel
from explauto.exceptions import ExplautoBootstrapError
from explauto.utils import rand_bounds

model, seed, targets_csv = sys.argv[1], int(sys.argv[2]), sys.argv[3]
samples = int(sys.argv[4]) if len(sys.argv) > 4 else 10000
np.random.seed(seed)
env = Environment.from_configuration('simple_arm', 'high_dimensional')
sm = SensorimotorModel.from_configuration(env.conf, model, 'default')
im = InterestModel.from_configuration(env.conf, env.conf.s_dims, 'random')
t0 = time.time()
for t in range(samples):
    goal = im.sample()
    try:
        m = sm.inverse_prediction(goal)
    except ExplautoBootstrapError:
        m = rand_bounds(env.conf.bounds[:, env.conf.m_dims]).flatten()
    s = env.update(m)
    sm.update(m, s)
learn_s = time.time() - t0
rows = list(csv.DictReader(open(targets_csv)))
goals = np.array([[float(r['target_x']), float(r['target_y'])] for r in rows])
sm.mode = 'exploit'
env.noise = 0.0
errors = []
for g in goals:
    m = sm.inverse_prediction(g)
    s = env.compute_sensori_effect(env.compute_motor_command(m))
    errors.append(np.linalg.norm(s - g))
print(f"{model} seed {seed}: {samples} samples in {learn_s:.2f} s, mean test error {1000*np.mean(errors):.1f} mm on {len(goals)} targets")
