"""Small vehicle descriptions built in code, with closed-form answers in the tests."""

import copy

import pytest

QUARTER_CAR = {
    'version': 1, 'name': 'quarter_car', 'kind': 'road', 'default_point': 'body',
    'parameters': {'m_s': 250.0, 'm_u': 35.0, 'k_s': 16000.0, 'c_s': 1000.0,
                   'k_t': 160000.0, 'c_t': 0.0},
    'bodies': {
        'body': {'mass': 'm_s', 'cg': [0, 0, 0.5], 'dofs': ['z']},
        'wheel': {'mass': 'm_u', 'cg': [0, 0, 0.3], 'dofs': ['z']},
    },
    'contacts': {'road': {'x': 0.0, 'y': 0.0, 'direction': 'vertical'}},
    'connections': {
        'suspension': {'direction': [0, 0, 1], 'stiffness': 'k_s', 'damping': 'c_s',
                       'elements': [['body', 'wheel', [0, 0, 0.4]]]},
        'tyre': {'direction': [0, 0, 1], 'stiffness': 'k_t', 'damping': 'c_t',
                 'elements': [['wheel', 'road', [0, 0, 0]]]},
    },
    'points': {'body': {'body': 'body', 'at': [0, 0, 0.5]}},
}

HALF_CAR = {
    'version': 1, 'name': 'half_car', 'kind': 'road', 'default_point': 'centre',
    'parameters': {'m': 1200.0, 'I_y': 1800.0, 'a': 1.1, 'b': 1.4, 'k_f': 30000.0,
                   'k_r': 26000.0},
    'bodies': {'body': {'mass': 'm', 'inertia': [0, 'I_y', 0], 'cg': [0, 0, 0.6],
                        'dofs': ['z', 'pitch']}},
    'contacts': {'front': {'x': 'a', 'y': 0.0}, 'rear': {'x': '-b', 'y': 0.0}},
    'connections': {
        'front': {'direction': [0, 0, 1], 'stiffness': 'k_f',
                  'elements': [['body', 'front', ['a', 0, 0.3]]]},
        'rear': {'direction': [0, 0, 1], 'stiffness': 'k_r',
                 'elements': [['body', 'rear', ['-b', 0, 0.3]]]},
    },
    'points': {'centre': {'body': 'body', 'at': [0, 0, 1.0]}},
}

FREE_WHEELSET = {
    'version': 1, 'name': 'free_wheelset', 'kind': 'rail', 'default_point': 'axle',
    'parameters': {'m': 1300.0, 'I_z': 750.0, 'f': 1.0e10, 'lam': 0.15, 'r0': 0.4575,
                   'b': 0.75},
    'bodies': {'wheelset': {'mass': 'm', 'inertia': [0, 0, 'I_z'], 'cg': [0, 0, 'r0'],
                            'dofs': ['y', 'yaw']}},
    'contacts': {'alignment': {'x': 0.0, 'y': 0.0, 'direction': 'lateral'}},
    'wheel_rail': {'f11': 'f', 'f22': 'f', 'f23': 0.0, 'f33': 0.0, 'conicity': 'lam',
                   'rolling_radius': 'r0', 'half_contact_spacing': 'b',
                   'axle_load': 1.0e-6,  # no gravitational stiffness: the kinematic limit
                   'wheelsets': [{'body': 'wheelset', 'rail': 'alignment'}]},
    'points': {'axle': {'body': 'wheelset', 'at': [0, 0, 'r0']}},
}


@pytest.fixture
def quarter_car():
    return copy.deepcopy(QUARTER_CAR)


@pytest.fixture
def half_car():
    return copy.deepcopy(HALF_CAR)


@pytest.fixture
def free_wheelset():
    return copy.deepcopy(FREE_WHEELSET)
